#!/bin/sh
# tools/hub_run.sh REC RESULTS [FRAMES] - run a recording through the hub
# firmware under qemu (make firmware-run REC=...).
#   1. REC -> wire-format frames on the host (skeltrack replay --to-file:
#      labels dropped, frames shuffled as `track` does)
#   2. qemu-system-arm -M mps2-an500 -semihosting: the firmware reads the
#      frames file and writes RESULTS through semihosting; bounded by
#      HUB_TIMEOUT seconds (default 600)
# Environment: BUILD (build), QEMU_ARM (qemu-system-arm), HUB_TIMEOUT,
# HUB_ICOUNT=1 adds -icount shift=0 (one instruction = 1 ns of virtual time,
# so the firmware's clock counts instructions), HUB_MODEL (sheep),
# HUB_LOG (qemu's console output, default RESULTS.log).
set -u
REC=${1:?usage: hub_run.sh REC RESULTS [FRAMES]}
OUT=${2:?usage: hub_run.sh REC RESULTS [FRAMES]}
FRAMES=${3:-${OUT%.skw}.frames.skw}
BUILD=${BUILD:-build}
QEMU_ARM=${QEMU_ARM:-qemu-system-arm}
HUB_TIMEOUT=${HUB_TIMEOUT:-600}
HUB_MODEL=${HUB_MODEL:-sheep}
HUB_LOG=${HUB_LOG:-${OUT%.skw}.log}
ELF=$BUILD/hub/skeltrack-hub.elf
[ -f "$ELF" ] || { echo "hub_run: $ELF missing (make firmware)" >&2; exit 2; }
mkdir -p "$(dirname "$OUT")" "$(dirname "$FRAMES")"
"$BUILD/skeltrack" replay "$REC" --to-file "$FRAMES" --quiet || exit 1
case "$FRAMES$OUT" in *" "* | *,*) echo "hub_run: paths must not contain spaces or commas" >&2; exit 2 ;; esac
icount=""
[ "${HUB_ICOUNT:-0}" = 1 ] && icount="-icount shift=0"
# shellcheck disable=SC2086
timeout "$HUB_TIMEOUT" "$QEMU_ARM" -M mps2-an500 -nographic -monitor none -serial null $icount \
    -semihosting-config enable=on,target=native,arg=skeltrack-hub,arg="$FRAMES",arg="$OUT",arg="$HUB_MODEL" \
    -kernel "$ELF" >"$HUB_LOG" 2>&1
rc=$?
cat "$HUB_LOG"
if [ "$rc" -eq 124 ]; then
    echo "hub_run: qemu timed out after ${HUB_TIMEOUT}s" >&2
    exit 1
fi
[ "$rc" -eq 0 ] || { echo "hub_run: firmware exited with status $rc" >&2; exit 1; }
echo "hub_run: results in $OUT"
