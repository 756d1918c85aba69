#!/bin/sh
# Run every test binary given; print a closing line "N passed, N failed".
# A binary passes when it exits 0 (CMocka exits non-zero on any failure).
pass=0; fail=0; failed=""
for t in "$@"; do
    echo "== $t"
    if "$t"; then pass=$((pass + 1)); else fail=$((fail + 1)); failed="$failed $t"; fi
done
echo
[ -n "$failed" ] && echo "failed:$failed"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
