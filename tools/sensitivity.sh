#!/usr/bin/env bash
# sensitivity.sh REC [ORDERS] [-- TRACK ARGS]: how much a real recording's labeling
# accuracy depends on the exact proportions of the model (docs/results.md, "Session 19").
# The human model as built in, and with its arms (forelimb), legs (hindlimb) or trunk
# (trunk, neck, head) 1 % shorter or longer (`skeltrack models human --write --scale`);
# each tracked with --init posedb at frame orders --seed 1..ORDERS (default 12).
# Prints one line per build (mean over the orders, then each order) and the mean
# over every run. Environment: SKELTRACK (the binary, default build/skeltrack),
# POSEDB (default build/posedb/human.skdb), JOBS (parallel runs, default 2).
set -euo pipefail
rec=${1:?usage: sensitivity.sh REC [ORDERS] [-- TRACK ARGS]}
shift
orders=12
if [ $# -gt 0 ] && [ "$1" != "--" ]; then orders=$1; shift; fi
if [ $# -gt 0 ] && [ "$1" = "--" ]; then shift; fi
bin=${SKELTRACK:-build/skeltrack}
db=${POSEDB:-build/posedb/human.skdb}
jobs=${JOBS:-2}
[ -x "$bin" ] || { echo "sensitivity.sh: $bin not built (make)" >&2; exit 1; }
[ -f "$db" ] || { echo "sensitivity.sh: $db missing (make posedb)" >&2; exit 1; }
[ -f "$rec" ] || { echo "sensitivity.sh: $rec not found" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
builds="default forelimb=0.99 forelimb=1.01 hindlimb=0.99 hindlimb=1.01 trunk=0.99 trunk=1.01"
for b in $builds; do
    case $b in
        default) "$bin" models human --write "$tmp/$b.model" ;;
        trunk=*) f=${b#trunk=}; "$bin" models human --write "$tmp/$b.model" --scale "trunk=$f" --scale "neck=$f" --scale "head=$f" ;;
        *) "$bin" models human --write "$tmp/$b.model" --scale "$b" ;;
    esac
done
run() { # build seed
    "$bin" track --model "$tmp/$1.model" --init posedb --posedb "$db" --in "$rec" --seed "$2" "${@:3}" \
        | sed -n 's/^labeling_accuracy: //p' > "$tmp/$1.$2.acc"
}
n=0
for b in $builds; do
    for s in $(seq 1 "$orders"); do
        run "$b" "$s" "$@" &
        n=$((n + 1))
        if [ $((n % jobs)) -eq 0 ]; then wait; fi
    done
done
wait
for b in $builds; do
    for s in $(seq 1 "$orders"); do
        v=$(cat "$tmp/$b.$s.acc")
        [ -n "$v" ] || { echo "sensitivity.sh: no labeling accuracy for $b, order $s" >&2; exit 1; }
        echo "$b $s $v"
    done
done | awk -v k="$orders" '
    { a[$1] = a[$1] sprintf(" %.4f", $3); s[$1] += $3; t += $3; n++; if (!($1 in o)) { o[$1] = ++nb; nm[nb] = $1 } }
    END { for (i = 1; i <= nb; i++) printf "%-14s mean %.4f  orders%s\n", nm[i], s[nm[i]] / k, a[nm[i]];
          printf "all builds     mean %.4f over %d runs\n", t / n, n }'
