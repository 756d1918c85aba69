#!/usr/bin/env bash
# tools/fuzz.sh - `make fuzz`: build every tests/fuzz/fuzz_*.c as a libFuzzer
# target with clang (-fsanitize=fuzzer,address,undefined), seed its corpus,
# replay the kept regression inputs (tests/fuzz/regress/<target>/), then fuzz
# each target for FUZZ_S seconds. Fails on any crash, leak, timeout or
# sanitizer report; the failing input is left in $FUZZ_DIR/artifacts/<target>/.
#
# Everything is written under $FUZZ_DIR (build/fuzz): objects, binaries, the
# corpora corpus_<target>/ (kept between runs, so they grow) and the logs.
#
# Environment (all optional):
#   FUZZ_S        seconds of fuzzing per target (60)
#   FUZZ_TIMEOUT  seconds one input may take before it counts as a hang (30: one
#                 standing-start search takes ~1 s under the sanitizers)
#   FUZZ_TARGETS  the targets to run, e.g. "fuzz_tracker fuzz_trc" (all)
#   FUZZ_JOBS     targets fuzzed at the same time (1; at most 2 on CI)
#   FUZZ_DIR      build directory (build/fuzz)
#   FUZZ_CC       compiler (clang)
#   DATA          shared data folder for the reader seeds (../shared/data)
set -u
cd "$(dirname "$0")/.." || exit 2

FUZZ_S=${FUZZ_S:-60}
FUZZ_TIMEOUT=${FUZZ_TIMEOUT:-30}
FUZZ_JOBS=${FUZZ_JOBS:-1}
FUZZ_DIR=${FUZZ_DIR:-build/fuzz}
FUZZ_CC=${FUZZ_CC:-clang}
DATA=${DATA:-../shared/data}
unset MAKEFLAGS MFLAGS MAKELEVEL

die() { echo "fuzz: $*" >&2; exit 1; }

command -v "$FUZZ_CC" >/dev/null 2>&1 || die "$FUZZ_CC not installed (Debian: apt-get install clang libclang-rt-14-dev)"
mkdir -p "$FUZZ_DIR/obj" "$FUZZ_DIR/bin" "$FUZZ_DIR/logs" || exit 1

# libFuzzer present? (Debian: libclang-rt-14-dev)
printf '#include <stdint.h>\n#include <stddef.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n);\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n' \
    >"$FUZZ_DIR/obj/probe.c"
"$FUZZ_CC" -fsanitize=fuzzer,address "$FUZZ_DIR/obj/probe.c" -o "$FUZZ_DIR/obj/probe" >"$FUZZ_DIR/logs/probe.log" 2>&1 ||
    die "$FUZZ_CC cannot link -fsanitize=fuzzer (install libclang-rt-14-dev): $(head -n 3 "$FUZZ_DIR/logs/probe.log" | tr '\n' ' ')"

SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
CFLAGS="-std=c99 -D_POSIX_C_SOURCE=200809L -g -O2 -ffp-contract=off -fno-fast-math -Wall -Wextra -Wno-unused-parameter"
INC="-Icore/include -Iport -Isim"

# ---- libraries: core and sim, instrumented for coverage --------------------------
SRCS=$(ls core/src/*.c port/sk_wire.c; ls sim/*.c | grep -v -E '^sim/(main|cmd_[a-z_]+)\.c$')
HDR_NEWEST=$(ls -t core/include/skeltrack/*.h sim/*.h port/*.h tools/fuzz.sh 2>/dev/null | head -n 1)
todo=()
for s in $SRCS; do
    o=$FUZZ_DIR/obj/$(echo "${s%.c}" | tr / _).o
    if [ ! -f "$o" ] || [ "$s" -nt "$o" ] || [ "$HDR_NEWEST" -nt "$o" ]; then todo+=("$s"); fi
done
if [ "${#todo[@]}" -gt 0 ]; then
    echo "fuzz: compiling ${#todo[@]} sources with $($FUZZ_CC --version | head -n 1)"
    # shellcheck disable=SC2016
    printf '%s\n' "${todo[@]}" | CC_="$FUZZ_CC" F="$CFLAGS $INC $SAN -fsanitize=fuzzer-no-link" D="$FUZZ_DIR/obj" \
        xargs -P 2 -I{} sh -c 's={}; o=$D/$(echo "${s%.c}" | tr / _).o; $CC_ $F -c "$s" -o "$o" || { echo "FAILED: $s"; exit 1; }' ||
        die "compile failed"
fi
rm -f "$FUZZ_DIR/libcore.a" "$FUZZ_DIR/libsim.a"
ar rcs "$FUZZ_DIR/libcore.a" "$FUZZ_DIR"/obj/core_src_*.o || exit 1
ar rcs "$FUZZ_DIR/libsim.a" "$FUZZ_DIR"/obj/sim_*.o "$FUZZ_DIR"/obj/port_*.o || exit 1
LIBS="$FUZZ_DIR/libsim.a $FUZZ_DIR/libcore.a -lm -lpthread"

# ---- targets --------------------------------------------------------------------
ALL_TARGETS=$(for f in tests/fuzz/fuzz_*.c; do basename "${f%.c}"; done)
TARGETS=${FUZZ_TARGETS:-$ALL_TARGETS}
for t in $TARGETS; do
    [ -f "tests/fuzz/$t.c" ] || die "no tests/fuzz/$t.c"
    "$FUZZ_CC" $CFLAGS $INC $SAN -fsanitize=fuzzer "tests/fuzz/$t.c" $LIBS -o "$FUZZ_DIR/bin/$t" ||
        die "link of $t failed"
done
"$FUZZ_CC" $CFLAGS $INC $SAN -fsanitize=fuzzer-no-link tests/fuzz/seed_gen.c $LIBS -o "$FUZZ_DIR/bin/seed_gen" ||
    die "link of seed_gen failed"

# ---- seed corpora ------------------------------------------------------------------
for t in $ALL_TARGETS; do mkdir -p "$FUZZ_DIR/corpus_$t" "$FUZZ_DIR/artifacts/$t"; done
ASAN_OPTIONS=detect_leaks=0 "$FUZZ_DIR/bin/seed_gen" "$FUZZ_DIR" || die "seed_gen failed"
if [ -d "$DATA" ]; then
    # the readers' seeds: the real files, cut to their first 64 KiB / 60 rows
    for f in "$DATA"/c3d/*.c3d "$DATA"/hdm05/*.c3d; do
        [ -f "$f" ] && head -c 65536 "$f" >"$FUZZ_DIR/corpus_fuzz_c3d/real_$(basename "$f")"
    done
    for f in "$DATA"/trc/*.trc "$DATA"/mouse/*.trc; do
        [ -f "$f" ] && head -n 60 "$f" >"$FUZZ_DIR/corpus_fuzz_trc/real_$(basename "$f")"
    done
else
    echo "fuzz: $DATA not found: reader seeds are the synthetic ones only"
fi
for f in models/*.model; do [ -f "$f" ] && cp "$f" "$FUZZ_DIR/corpus_fuzz_modelfile/"; done
if [ -d "$FUZZ_DIR/corpus_fuzz_bvh" ] && [ -d "$DATA/bvh" ]; then
    # the hierarchy and the first frames of each capture
    for f in "$DATA"/bvh/*.bvh; do
        [ -f "$f" ] || continue
        awk '/^Frames:/ { print "Frames: 5"; next } { print } /^Frame Time:/ { n = 1; next } n { if (++n > 5) exit }' "$f" \
            >"$FUZZ_DIR/corpus_fuzz_bvh/real_$(basename "$f")"
    done
fi

# ---- run -----------------------------------------------------------------------------
# LeakSanitizer does not work everywhere (ptrace, some containers): probe it.
leaks=1
if ! ASAN_OPTIONS=detect_leaks=1 "$FUZZ_DIR/obj/probe" -runs=1 >/dev/null 2>&1; then leaks=0; fi
export ASAN_OPTIONS="detect_leaks=$leaks:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

max_len() {
    case $1 in
        fuzz_c3d | fuzz_trc | fuzz_tracker | fuzz_bvh) echo 65536 ;;
        *) echo 16384 ;;
    esac
}

run_one() { # run_one TARGET: 0 clean, 1 a finding
    local t=$1 bin=$FUZZ_DIR/bin/$1 log=$FUZZ_DIR/logs/$1.log reg=tests/fuzz/regress/$1 rc
    : >"$log"
    if [ -d "$reg" ] && [ -n "$(ls -A "$reg" 2>/dev/null)" ]; then
        "$bin" -timeout="$FUZZ_TIMEOUT" -rss_limit_mb=2048 "$reg"/* >>"$log" 2>&1
        rc=$?
        if [ "$rc" -ne 0 ]; then
            echo "fuzz: FAIL $t: a kept regression input of $reg fails again (rc $rc); log $log"
            grep -E 'ERROR|SUMMARY|runtime error|Running:' "$log" | head -n 20 | sed 's/^/    /'
            return 1
        fi
    fi
    "$bin" -max_total_time="$FUZZ_S" -timeout="$FUZZ_TIMEOUT" -rss_limit_mb=2048 -max_len="$(max_len "$t")" \
        -print_final_stats=1 -artifact_prefix="$FUZZ_DIR/artifacts/$t/" "$FUZZ_DIR/corpus_$t" >>"$log" 2>&1
    rc=$?
    local execs corp
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    corp=$(ls "$FUZZ_DIR/corpus_$t" | wc -l)
    if [ "$rc" -ne 0 ]; then
        echo "fuzz: FAIL $t (rc $rc) after ${execs:-?} executions; input in $FUZZ_DIR/artifacts/$t/; log $log"
        grep -E 'ERROR|SUMMARY|runtime error|Test unit written' "$log" | head -n 20 | sed 's/^/    /'
        return 1
    fi
    echo "fuzz: PASS $t: ${execs:-?} executions in ${FUZZ_S} s, corpus $corp inputs (detect_leaks=$leaks)"
}

echo "fuzz: ${FUZZ_S} s per target, timeout ${FUZZ_TIMEOUT} s per input: $(echo $TARGETS)"
failed=""
if [ "$FUZZ_JOBS" -gt 1 ]; then
    pids=()
    names=()
    for t in $TARGETS; do
        while [ "$(jobs -rp | wc -l)" -ge "$FUZZ_JOBS" ]; do sleep 1; done
        run_one "$t" &
        pids+=($!)
        names+=("$t")
    done
    for i in "${!pids[@]}"; do wait "${pids[$i]}" || failed="$failed ${names[$i]}"; done
else
    for t in $TARGETS; do run_one "$t" || failed="$failed $t"; done
fi
if [ -n "$failed" ]; then
    echo "fuzz: FAILED:$failed"
    exit 1
fi
echo "fuzz: all targets clean"
