#!/bin/sh
# tools/hub_stack.sh [BUILD] - the deepest stack of the hub firmware from the
# cross build's -fstack-usage/-fcallgraph-info=su output (build/hub/obj/**.ci):
# the heaviest call chain from Reset_Handler (no recursion in the code, so
# the graph is a DAG; calls through pointers - the port's functions, called
# by sk_loop_poll - are added by name). Library functions (newlib libm, memcpy)
# have no .ci file and count 0 here; their frames are small (see docs/hub.md).
BUILD=${1:-${BUILD:-build}}
find "$BUILD/hub/obj" -name '*.ci' | xargs python3 -c '
import re, sys
size, edges = {}, {}
for p in sys.argv[1:]:
    t = open(p).read()
    for m in re.finditer(r"node: \{ title: \"([^\"]+)\" label: \"([^\"]*)\"", t):
        b = re.search(r"(\d+) bytes", m.group(2))
        if b: size[m.group(1)] = max(size.get(m.group(1), 0), int(b.group(1)))
    for m in re.finditer(r"edge: \{ sourcename: \"([^\"]+)\" targetname: \"([^\"]+)\"", t):
        edges.setdefault(m.group(1), set()).add(m.group(2))
ind = ["hub_frame_read", "hub_result_write", "hub_now_us", "hub_log"]
for s in ["sk_loop_poll", "sk_loop_report"]:
    edges.setdefault(s, set()).update(ind)
memo = {}
def deep(f, path=()):
    if f in path: return (0, [f + " (recursion!)"])
    if f in memo: return memo[f]
    best = (0, [])
    for g in edges.get(f, ()):
        d = deep(g, path + (f,))
        if d[0] > best[0]: best = d
    r = (size.get(f, 0) + best[0], [f] + best[1])
    memo[f] = r
    return r
d, chain = deep("Reset_Handler")
print("deepest stack from Reset_Handler: %d bytes" % d)
print("  " + " -> ".join("%s(%d)" % (f, size.get(f, 0)) for f in chain))
'
