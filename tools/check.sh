#!/usr/bin/env bash
# tools/check.sh - the gates of STYLE.md ("make check"); docs/misra.md says
# what each one proves and lists the deviations.
#
#   tools/check.sh            run every gate
#   tools/check.sh misra nm   run only the named gates (names as printed)
#
# Each gate prints one summary line "check: PASS|FAIL|SKIP <gate> (<s>s) <note>";
# a failing gate also prints its findings (the whole log is in $CHECK_DIR/logs).
# The script exits non-zero when any gate fails.
#
# Environment (all optional):
#   BUILD           normal build dir whose build/core/*.o|.su are checked (build)
#   CHECK_DIR       scratch dir of the gates ($BUILD/check)
#   ASAN_BUILD      build dir of the sanitizer run (build/asan)
#   DATA            shared data folder for the tests (the Makefile's default)
#   JOBS            parallel jobs, at most 2 on the CI machine (2)
#   SK_STACK_LIMIT  bytes of stack one core function may use (2048)
#   SK_STACK_ALLOW  space-separated functions allowed an unbounded ("dynamic")
#                   frame; keep empty, every entry needs a deviation in docs/misra.md
#   SK_STACK_STRICT 1: also fail on gcc's "dynamic,bounded" entries (0)
set -u
cd "$(dirname "$0")/.." || exit 2

BUILD=${BUILD:-build}
CHECK_DIR=${CHECK_DIR:-$BUILD/check}
ASAN_BUILD=${ASAN_BUILD:-build/asan}
JOBS=${JOBS:-2}
MAKE=${MAKE:-make}
SK_STACK_LIMIT=${SK_STACK_LIMIT:-2048}
SK_STACK_ALLOW=${SK_STACK_ALLOW:-}
SK_STACK_STRICT=${SK_STACK_STRICT:-0}
LOGS=$CHECK_DIR/logs
# The inner makes get their variables explicitly, not from an outer make.
unset MAKEFLAGS MFLAGS MAKELEVEL

# The strict warning set of STYLE.md, for core/ and port/.
STRICT_FLAGS="-std=c99 -pedantic -Wall -Wextra -Werror -Wconversion -Wdouble-promotion
 -Wfloat-equal -Wshadow -Wcast-align -Wvla -Wundef -Wmissing-prototypes
 -Wstrict-prototypes -ffp-contract=off -O2"

# clang-tidy: these checks, minus the noisy ones below (reasons in
# docs/misra.md, "Other gates").
TIDY_CHECKS='-*,clang-analyzer-*,bugprone-*,cert-*'
TIDY_OFF='bugprone-easily-swappable-parameters'

# Symbols core/ must not reference (heap, stdio, process exit, environment,
# clocks, signals, non-local jumps). Extended regex on nm's undefined symbols.
NM_DENY='^(malloc|calloc|realloc|reallocarray|free|aligned_alloc|posix_memalign|memalign|valloc|pvalloc|strdup|strndup|alloca|__libc_.*alloc|'
NM_DENY+='printf|fprintf|vprintf|vfprintf|dprintf|sprintf|snprintf|vsprintf|vsnprintf|asprintf|vasprintf|__.*printf.*|'
NM_DENY+='puts|fputs|putchar|fputc|putc|_IO_.*|fopen|fopen64|freopen|fdopen|fclose|fread|fwrite|fflush|fseek|fseeko|ftell|ftello|rewind|'
NM_DENY+='fgets|fgetc|getc|getchar|gets|ungetc|scanf|fscanf|sscanf|vscanf|vsscanf|vfscanf|__isoc99_.*|__isoc23_.*|perror|'
NM_DENY+='setvbuf|setbuf|tmpfile|tmpnam|remove|rename|stdin|stdout|stderr|open|close|read|write|'
NM_DENY+='abort|exit|_exit|_Exit|atexit|quick_exit|at_quick_exit|__assert_fail|__assert|assert|system|getenv|'
NM_DENY+='time|clock|gettimeofday|clock_gettime|rand|srand|signal|raise|setjmp|longjmp|_setjmp|__longjmp_chk)$'

mkdir -p "$LOGS"
FAILED=()
SUMMARY=()

want() { # is gate $1 selected on the command line?
    [ "$#" -ge 1 ] || return 1
    local g=$1
    shift
    [ "${#SELECTED[@]}" -eq 0 ] && return 0
    local s
    for s in "${SELECTED[@]}"; do
        case "$g" in "$s" | "$s"-*) return 0 ;; esac
    done
    return 1
}

# run_gate NAME CMD...: run CMD with output in $LOGS/NAME.log; a gate writes a
# one-line note to $LOGS/NAME.note and its detail lines to $LOGS/NAME.show
# (printed on pass and fail alike); the last 60 log lines show on a failure
# without a .show file.
run_gate() {
    local name=$1
    shift
    want "$name" || return 0
    local log=$LOGS/$name.log t0 t1 rc note=""
    rm -f "$LOGS/$name.note" "$LOGS/$name.show"
    t0=$(date +%s)
    "$@" >"$log" 2>&1
    rc=$?
    t1=$(date +%s)
    [ -f "$LOGS/$name.note" ] && note=$(cat "$LOGS/$name.note")
    local line
    if [ "$rc" -eq 0 ]; then
        line=$(printf 'check: PASS %-14s (%ss) %s' "$name" "$((t1 - t0))" "$note")
    elif [ "$rc" -eq 77 ]; then
        line=$(printf 'check: SKIP %-14s (%ss) %s' "$name" "$((t1 - t0))" "$note")
    else
        line=$(printf 'check: FAIL %-14s (%ss) %s' "$name" "$((t1 - t0))" "$note")
        FAILED+=("$name")
    fi
    if [ -s "$LOGS/$name.show" ]; then
        sed 's/^/    /' "$LOGS/$name.show"
    elif [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
        tail -n 60 "$log" | sed 's/^/    /'
    fi
    echo "$line"
    SUMMARY+=("$line")
}

note() { printf '%s\n' "$*" >"$LOGS/$CUR.note"; }
show() { cat >>"$LOGS/$CUR.show"; }

CORE_SRC=$(ls core/src/*.c 2>/dev/null)
PORT_SRC=$(ls port/*.c port/host/*.c 2>/dev/null)

# ---- a. strict warnings, gcc and clang -----------------------------------
gate_warn() { # $1 = compiler
    CUR=warn-$1
    local cc=$1 out=$CHECK_DIR/warn-$1 n=0 f
    if ! command -v "$cc" >/dev/null 2>&1; then
        note "$cc not installed"
        return 77
    fi
    rm -rf "$out"
    mkdir -p "$out"
    # one compile per line: file, extra flags (port/ is POSIX host code)
    {
        for f in $CORE_SRC; do printf '%s\n' "$f"; done
        for f in $PORT_SRC; do printf '%s\n' "$f"; done
    } >"$out/list"
    n=$(wc -l <"$out/list")
    # shellcheck disable=SC2016
    CC_="$cc" OUT="$out" FLAGS="$STRICT_FLAGS" xargs -P "$JOBS" -I{} sh -c '
        f={}; o=$OUT/$(echo "$f" | tr / _).o
        case $f in port/*) extra="-Iport -D_POSIX_C_SOURCE=200809L" ;; *) extra="" ;; esac
        $CC_ $FLAGS -Icore/include $extra -c "$f" -o "$o" || { echo "FAILED: $f"; exit 1; }' \
        <"$out/list"
    local rc=$?
    note "$n files, $($cc --version | head -n 1)"
    [ "$rc" -eq 0 ] || { grep -E 'error|warning|FAILED' "$LOGS/$CUR.log" | head -n 80 | show; return 1; }
}

# ---- b. cppcheck: MISRA C:2012 addon, then the plain checks ---------------
# Deviations are the rows "| SK-DEV-nn | rule | `glob` ... | ..." of
# docs/misra.md; each becomes --suppress=misra-c2012-<rule>:<glob>.
misra_suppressions() {
    awk -F'|' '/^\| *SK-DEV-[0-9]+ *\|/ {
        if (!match($3, /[0-9]+\.[0-9]+/)) next
        rule=substr($3, RSTART, RLENGTH)
        where=$4
        while (match(where, /`[^`]+`/)) {
            g=substr(where, RSTART + 1, RLENGTH - 2)
            print "--suppress=misra-c2012-" rule ":" g
            where=substr(where, RSTART + RLENGTH)
        }
    }' docs/misra.md 2>/dev/null
}

gate_misra() {
    CUR=misra
    command -v cppcheck >/dev/null || { note "cppcheck not installed"; return 1; }
    local sup
    mapfile -t sup < <(misra_suppressions)
    [ -f docs/misra.md ] || { note "docs/misra.md missing"; return 1; }
    local cbd=$CHECK_DIR/cppcheck-misra
    rm -rf "$cbd"
    mkdir -p "$cbd"
    echo "cppcheck $(cppcheck --version); deviations: ${sup[*]}"
    # -U: the optional board header is not part of the checked configuration.
    cppcheck --addon=misra --std=c99 -Icore/include -USK_CONFIG_USER_HEADER \
        --cppcheck-build-dir="$cbd" -q --error-exitcode=1 \
        --template='{file}:{line}: {id} ({severity}) {message}' \
        "${sup[@]}" core/src 2>&1 | sed 's/ (use --rule-texts=<file> to get proper output)//'
    local rc=${PIPESTATUS[0]}
    local log=$LOGS/$CUR.log n crash
    n=$(grep -cE '^[^ ]+:[0-9]+: ' "$log")
    crash=$(grep -cE 'Bailing out|internal error|Traceback|Failed to execute' "$log")
    note "$n findings, ${#sup[@]} deviation scopes, addon errors: $crash"
    if [ "$n" -gt 0 ]; then
        grep -E '^[^ ]+:[0-9]+: ' "$log" | grep -oE 'misra-c2012-[0-9]+\.[0-9]+' | sort | uniq -c | sort -rn |
            awk '{printf "%s x%s  ", $2, $1} END {print ""}' | show
        grep -E '^[^ ]+:[0-9]+: ' "$log" | sort -t: -k1,1 -k2,2n | head -n 150 | show
    fi
    [ "$crash" -gt 0 ] && grep -E 'Bailing out|Error:' "$log" | head -n 5 | show
    [ "$rc" -eq 0 ] && [ "$n" -eq 0 ] && [ "$crash" -eq 0 ]
}

gate_cppcheck() {
    CUR=cppcheck
    command -v cppcheck >/dev/null || { note "cppcheck not installed"; return 1; }
    cppcheck --enable=warning,style,performance,portability --error-exitcode=1 \
        --std=c99 -Icore/include -USK_CONFIG_USER_HEADER -q \
        --template='{file}:{line}: {id} ({severity}) {message}' core/src 2>&1
    local rc=${PIPESTATUS[0]} n
    n=$(grep -cE '^[^ ]+:[0-9]+: ' "$LOGS/$CUR.log")
    note "$n findings"
    [ "$n" -gt 0 ] && grep -E '^[^ ]+:[0-9]+: ' "$LOGS/$CUR.log" | head -n 80 | show
    [ "$rc" -eq 0 ] && [ "$n" -eq 0 ]
}

# ---- c. clang-tidy ------------------------------------------------------------
gate_tidy() {
    CUR=clang-tidy
    local tidy=""
    for t in clang-tidy clang-tidy-14 clang-tidy-15 clang-tidy-16; do
        command -v "$t" >/dev/null && { tidy=$t; break; }
    done
    [ -n "$tidy" ] || { note "clang-tidy not installed"; return 1; }
    local checks=$TIDY_CHECKS off
    for off in $TIDY_OFF; do checks="$checks,-$off"; done
    echo "$($tidy --version | grep -i version | head -n 1); checks $checks"
    # one file per process, JOBS at a time; every warning is an error
    # shellcheck disable=SC2086
    printf '%s\n' $CORE_SRC | xargs -P "$JOBS" -I{} "$tidy" --quiet --checks="$checks" \
        --warnings-as-errors='*' --header-filter='.*/core/(include|src)/.*' {} -- -std=c99 -Icore/include 2>&1
    local rc=$? n
    n=$(grep -cE '^[^ ]+:[0-9]+:[0-9]+: (warning|error):' "$LOGS/$CUR.log")
    note "$n findings ($tidy)"
    [ "$n" -gt 0 ] && grep -E '^[^ ]+:[0-9]+:[0-9]+: (warning|error):' "$LOGS/$CUR.log" |
        sed "s|^$PWD/||" | sort -u | head -n 80 | show
    [ "$rc" -eq 0 ] && [ "$n" -eq 0 ]
}

# ---- the normal build of core (objects and .su files in $BUILD/core) --------
core_objs() {
    local f
    for f in $CORE_SRC; do
        f=${f#core/src/}
        printf '%s\n' "$BUILD/core/${f%.c}.o"
    done
}

build_core() {
    local o
    # an object without its .su (built before -fstack-usage) is rebuilt
    for o in $(core_objs); do
        [ -f "$o" ] && [ ! -f "${o%.o}.su" ] && rm -f "$o"
    done
    "$MAKE" --no-print-directory -j"$JOBS" BUILD="$BUILD" "$BUILD/libskeltrack_core.a"
}

# ---- d. stack usage per function -------------------------------------------------
gate_stack() {
    CUR=stack
    build_core || { note "core build failed"; return 1; }
    local sus=() o
    for o in $(core_objs); do
        if [ ! -f "${o%.o}.su" ]; then
            echo "missing ${o%.o}.su: is -fstack-usage in CFLAGS_CORE?"
            note "missing .su files"
            return 1
        fi
        sus+=("${o%.o}.su")
    done
    # file:line:col:function <TAB> bytes <TAB> static|dynamic|dynamic,bounded
    cat "${sus[@]}" >"$CHECK_DIR/stack.su"
    awk -F'\t' -v lim="$SK_STACK_LIMIT" -v allow=" $SK_STACK_ALLOW " -v strict="$SK_STACK_STRICT" '
        { n = split($1, p, ":"); fn = p[n]; where = p[1] ":" p[2]
          if ($2 + 0 > lim) { print "FAIL over " lim ": " fn " " $2 " bytes (" $3 ") " where; bad++ }
          else if ($3 == "dynamic" && index(allow, " " fn " ") == 0) {
              print "FAIL unbounded frame: " fn " (" $3 ", >= " $2 " bytes) " where; bad++ }
          else if ($3 == "dynamic,bounded" && strict == 1 && index(allow, " " fn " ") == 0) {
              print "FAIL dynamic,bounded frame (SK_STACK_STRICT=1): " fn " " $2 " bytes " where; bad++ }
          else if ($3 != "static") { dyn++ }
          total++ }
        END { printf "NOTE %d functions, %d dynamic-but-bounded (bound checked), %d failing\n", total, dyn, bad
              exit (bad > 0) }' "$CHECK_DIR/stack.su" >"$CHECK_DIR/stack.verdict"
    local rc=$?
    cat "$CHECK_DIR/stack.verdict"
    {
        grep '^FAIL' "$CHECK_DIR/stack.verdict"
        echo "top 5 (bytes, kind, function, where):"
        sort -t"$(printf '\t')" -k2,2nr "$CHECK_DIR/stack.su" | head -n 5 |
            awk -F'\t' '{ n = split($1, p, ":"); printf "  %6d  %-16s %s  %s:%s\n", $2, $3, p[n], p[1], p[2] }'
    } | show
    note "limit $SK_STACK_LIMIT B/function; $(sed -n 's/^NOTE //p' "$CHECK_DIR/stack.verdict")"
    return $rc
}

# ---- e. nm: no heap, stdio, exit in core objects -----------------------------------
gate_nm() {
    CUR="nm"
    build_core || { note "core build failed"; return 1; }
    local o bad=0 found all
    for o in $(core_objs); do
        found=$(nm -u "$o" | awk '{print $NF}' | sed 's/@.*//' | grep -E "$NM_DENY" | sort -u | tr '\n' ' ')
        if [ -n "$found" ]; then
            echo "FORBIDDEN in $o: $found" | show
            bad=$((bad + 1))
        fi
    done
    # shellcheck disable=SC2046
    all=$(nm -u $(core_objs) 2>/dev/null | awk 'NF && $NF !~ /:$/ {print $NF}' | sed 's/@.*//' | sort -u | tr '\n' ' ')
    echo "external references of core: $all" | show
    note "$(core_objs | wc -l) objects, $bad with forbidden references"
    [ "$bad" -eq 0 ]
}

# ---- f. tests under ASan + UBSan -----------------------------------------------------
gate_asan() {
    CUR=asan-ubsan
    local san='-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1'
    local leaks=1 probe=$CHECK_DIR/lsan_probe
    # LeakSanitizer does not work everywhere (ptrace, some containers): probe it.
    printf 'int main(void) { return 0; }\n' >"$probe.c"
    if ! { ${CC:-cc} -fsanitize=address "$probe.c" -o "$probe" && ASAN_OPTIONS=detect_leaks=1 "$probe"; } >/dev/null 2>&1; then
        leaks=0
    fi
    export ASAN_OPTIONS="detect_leaks=$leaks:detect_stack_use_after_return=1:check_initialization_order=1:strict_string_checks=1:abort_on_error=0"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    echo "ASAN_OPTIONS=$ASAN_OPTIONS"
    "$MAKE" --no-print-directory -j"$JOBS" BUILD="$ASAN_BUILD" EXTRA_CFLAGS="$san" \
        ${DATA:+DATA="$DATA"} test
    local rc=$? log=$LOGS/$CUR.log
    # the flags must reach the link lines of the tests
    local links
    links=$(grep -cE -- "-o $ASAN_BUILD/tests/test_[A-Za-z0-9_]+ .*" "$log")
    if [ "$links" -gt 0 ] && grep -E -- "-o $ASAN_BUILD/tests/test_[A-Za-z0-9_]+ " "$log" | grep -qv -- '-fsanitize=address,undefined'; then
        echo "a test link line lacks -fsanitize" | show
        rc=1
    fi
    note "$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$log" | tail -n 1)${links:+, $links tests relinked}; detect_leaks=$leaks"
    if [ "$rc" -ne 0 ]; then
        grep -E 'ERROR: AddressSanitizer|ERROR: LeakSanitizer|runtime error:|SUMMARY:|^failed:|FAILED|error:' "$log" | head -n 40 | show
    fi
    return $rc
}

SELECTED=("$@")
echo "make check: gates of STYLE.md (logs in $LOGS)"
run_gate warn-gcc gate_warn gcc
run_gate warn-clang gate_warn clang
run_gate misra gate_misra
run_gate cppcheck gate_cppcheck
run_gate clang-tidy gate_tidy
run_gate stack gate_stack
run_gate nm gate_nm
run_gate asan-ubsan gate_asan

# ---- g. later gates ------------------------------------------------------------------
# Firmware cross-build and qemu run, hub-test: add them here, one run_gate each,
# e.g.
#   gate_firmware() { CUR=firmware; "$MAKE" --no-print-directory -j"$JOBS" firmware firmware-run; }
#   run_gate firmware gate_firmware
#   gate_hub() { CUR=hub-test; "$MAKE" --no-print-directory hub-test; }
#   run_gate hub-test gate_hub
gate_hub() { # make hub-test: firmware build, qemu run, host-vs-firmware comparison
    CUR=hub
    "$MAKE" --no-print-directory BUILD="$BUILD" hub-test
    local rc=$? log=$LOGS/$CUR.log
    if grep -q '^hub-test: SKIP' "$log"; then
        note "$(sed -n 's/^hub-test: SKIP //p' "$log" | head -n 1)"
        return 77
    fi
    note "$(sed -n 's/^hub-test: \(PASS\|FAIL\) *//p' "$log" | tail -n 1)"
    [ "$rc" -eq 0 ] || { grep -E 'FAIL|result:|error' "$log" | head -n 20 | show; return 1; }
}
run_gate hub gate_hub
# ---- end of later gates --------------------------------------------------------------

echo
echo "make check summary:"
for l in "${SUMMARY[@]}"; do echo "  $l"; done
if [ "${#FAILED[@]}" -gt 0 ]; then
    echo "make check: FAILED: ${FAILED[*]}"
    exit 1
fi
echo "make check: all gates passed"
