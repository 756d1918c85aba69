#!/bin/sh
# tools/hub_test.sh - make hub-test: the same loop on the host and on the
# hub firmware under qemu, one synthetic sheep recording (3 s at 300 Hz,
# 36 markers), outputs compared (docs/hub.md).
#
#  1. the shipped firmware (newlib) vs `skeltrack serve` (glibc): labels,
#     statuses and counts must be identical on every frame and poses equal
#     within 1e-5 m; reported BIT-IDENTICAL when they are. The core computes
#     atan2f/acosf itself (core/src/sk_mathf.c) because the two C libraries
#     differ there; the probe (3) shows that the functions it still takes
#     from libm agree.
#  3. the libm probe: which of sqrtf sinf cosf atan2f acosf expf differ
#     between newlib (qemu) and the host libc, on 20000 arguments each.
#  4. instructions per frame: the newlib run under qemu -icount shift=0.
# Skips (exit 0, message "hub-test: SKIP ...") without arm-none-eabi-gcc,
# newlib or qemu-system-arm.
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
MAKE=${MAKE:-make}
ARM_CC=${ARM_CC:-arm-none-eabi-gcc}
QEMU_ARM=${QEMU_ARM:-qemu-system-arm}
HUB_TIMEOUT=${HUB_TIMEOUT:-600}
SECONDS_REC=${HUB_TEST_SECONDS:-3}
export BUILD QEMU_ARM HUB_TIMEOUT
unset MAKEFLAGS MFLAGS MAKELEVEL

skip() { echo "hub-test: SKIP $*"; exit 0; }
command -v "$ARM_CC" >/dev/null 2>&1 || skip "$ARM_CC not installed (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)"
command -v "$QEMU_ARM" >/dev/null 2>&1 || skip "$QEMU_ARM not installed (apt-get install qemu-system-arm)"
printf '#include <math.h>\nint main(void){return 0;}\n' | "$ARM_CC" -mcpu=cortex-m7 -mthumb -mfloat-abi=hard \
    -mfpu=fpv5-d16 --specs=nano.specs -x c -c - -o /dev/null 2>/dev/null || skip "newlib for $ARM_CC missing (libnewlib-arm-none-eabi)"

H=$BUILD/hub
T=$H/test
mkdir -p "$T"
"$MAKE" --no-print-directory -j2 BUILD="$BUILD" all firmware "$H/hub-compare" \
    "$H/libm-probe.elf" "$H/libm-probe-host" >"$T/build.log" 2>&1 ||
    { tail -n 30 "$T/build.log"; echo "hub-test: FAIL build"; exit 1; }
if grep -E 'warning:' "$T/build.log" | grep -q .; then
    grep -E 'warning:' "$T/build.log"; echo "hub-test: FAIL warnings in the build"; exit 1
fi
fail=0

"$BUILD/skeltrack" synth --model sheep --seconds "$SECONDS_REC" --rate 300 --seed 7 \
    --out "$T/sheep.c3d" --truth "$T/sheep_truth.csv" >/dev/null || { echo "hub-test: FAIL synth"; exit 1; }
"$BUILD/skeltrack" replay "$T/sheep.c3d" --to-file "$T/frames.skw" --quiet || { echo "hub-test: FAIL replay"; exit 1; }

qemu_run() { # ELF RESULTS LOG [icount]
    # shellcheck disable=SC2086
    timeout "$HUB_TIMEOUT" "$QEMU_ARM" -M mps2-an500 -nographic -monitor none -serial null ${4:-} \
        -semihosting-config enable=on,target=native,arg=skeltrack-hub,arg="$T/frames.skw",arg="$2",arg=sheep \
        -kernel "$1" >"$3" 2>&1
}

# 1. shipped firmware (newlib) vs host (glibc); -icount for 4.
qemu_run "$H/skeltrack-hub.elf" "$T/hub.skw" "$T/hub.log" "-icount shift=0" ||
    { cat "$T/hub.log"; echo "hub-test: FAIL firmware run"; exit 1; }
"$BUILD/skeltrack" serve --in "$T/frames.skw" --out "$T/host.skw" --model sheep --init tpose --quiet >"$T/host.txt" ||
    { echo "hub-test: FAIL host serve"; exit 1; }
if "$H/hub-compare" "$T/host.skw" "$T/hub.skw" 1e-5 >"$T/cmp-newlib.txt"; then :; else fail=1; fi
echo "== firmware (newlib) vs host (glibc):"
sed 's/^/   /' "$T/cmp-newlib.txt"
if ! grep -q '^frames_with_label_differences: 0$' "$T/cmp-newlib.txt" ||
    ! grep -q '^frames_with_status_or_count_differences: 0$' "$T/cmp-newlib.txt" ||
    grep -q 'different lengths' "$T/cmp-newlib.txt"; then
    echo "hub-test: FAIL labels or statuses differ (newlib build)"
    fail=1
fi

# 3. libm probe
( cd "$T" && timeout 120 "$QEMU_ARM" -M mps2-an500 -nographic -monitor none -serial null \
    -semihosting-config enable=on,target=native -kernel "$PWD/../libm-probe.elf" >/dev/null 2>&1 ) ||
    echo "   (libm probe under qemu failed)"
(cd "$T" && mv -f libm-hub.bin libm-hub.bin 2>/dev/null)
"$H/libm-probe-host" >"$T/libm-host.bin"
echo "== libm probe (20000 arguments per function), newlib (hub) vs host libc:"
n=20000
k=0
for fn in sqrtf sinf cosf atan2f acosf expf; do
    d=$(cmp -l "$T/libm-hub.bin" "$T/libm-host.bin" 2>/dev/null |
        awk -v lo=$((k * 4 * n)) -v hi=$(((k + 1) * 4 * n)) '$1 > lo && $1 <= hi { w[int(($1 - 1) / 4)] = 1 } END { c = 0; for (i in w) c++; print c }')
    printf '   %-7s %s of %s results differ\n' "$fn" "${d:-?}" "$n"
    k=$((k + 1))
done

# 4. instructions per frame (virtual time under -icount shift=0: 1 ns = 1 instruction)
us=$(sed -n 's/.*step us sum \([0-9]*\).*/\1/p' "$T/hub.log")
fr=$(sed -n 's/^loop: frames \([0-9]*\).*/\1/p' "$T/hub.log")
mx=$(sed -n 's/.*step us sum [0-9]* max \([0-9]*\).*/\1/p' "$T/hub.log")
sfr=$(sed -n 's/^loop: steady frames \([0-9]*\) steady us sum.*/\1/p' "$T/hub.log")
sus=$(sed -n 's/^loop: steady frames [0-9]* steady us sum \([0-9]*\).*/\1/p' "$T/hub.log")
smx=$(sed -n 's/^loop: steady frames [0-9]* steady us sum [0-9]* max \([0-9]*\).*/\1/p' "$T/hub.log")
stk=$(sed -n 's/.*stack used \([0-9]*\).*/\1/p' "$T/hub.log")
if [ -n "$us" ] && [ -n "$fr" ] && [ "$fr" -gt 0 ]; then
    awk -v us="$us" -v fr="$fr" -v mx="$mx" -v sfr="$sfr" -v sus="$sus" -v smx="$smx" -v stk="$stk" 'BEGIN {
        ipf = us * 1000 / fr; spf = sus * 1000 / sfr
        printf "== firmware (qemu -icount shift=0: 1 instruction = 1 ns virtual; FPGA counter 25 MHz):\n"
        printf "   all %d frames: %.0f instructions per frame mean, max %.0f (the initialization frame)\n", fr, ipf, mx * 1000
        printf "   %d tracking frames: %.0f instructions per frame mean, max %.0f\n", sfr, spf, smx * 1000
        printf "   at 480 MHz, ~1 instruction per cycle: %.0f frames/s while tracking (%s), worst tracking frame %.2f ms, initialization %.0f ms\n", 480e6 / spf, (480e6 / spf >= 300 ? ">= 300 Hz" : "BELOW 300 Hz"), smx / 480, mx / 480
        printf "   stack watermark %d bytes\n", stk
    }'
fi
"${ARM_SIZE:-arm-none-eabi-size}" "$H/skeltrack-hub.elf" | sed 's/^/   /'
if grep -qE '(^| )(malloc|_malloc_r|free|_free_r|_sbrk|calloc|realloc)( |$)' "$H/skeltrack-hub.map"; then
    echo "hub-test: FAIL the firmware map references the heap"
    fail=1
fi
if grep -q '^result: BIT-IDENTICAL' "$T/cmp-newlib.txt"; then verdict="poses BIT-IDENTICAL"; else verdict="poses within 1e-5 m, not bit-identical ($(sed -n 's/^max_joint_diff_m: //p' "$T/cmp-newlib.txt") m)"; fi
if [ "$fail" -ne 0 ]; then
    echo "hub-test: FAIL"
    exit 1
fi
echo "hub-test: PASS shipped firmware and host: identical labels, $verdict"
