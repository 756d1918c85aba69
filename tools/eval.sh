#!/bin/sh
# make eval: the tracking figures of docs/results.md, measured by the
# project's own commands on recordings nobody tuned on: synthetic seeds
# 4001.. are used for evaluation only (tuning used others), and the real
# recordings of ../shared/data. Writes build/eval/*.json and the eval
# section of docs/results.md. Reports; never fails on a figure.
set -eu
B=${BUILD:-build}
S="$B/skeltrack"
DATA=${SKELTRACK_DATA:-../shared/data}
E="$B/eval"
mkdir -p "$E"
real_files() { # every real recording of $DATA, one path a line (no spaces in these names)
    for f in "$DATA"/c3d/*.c3d "$DATA"/trc/*.trc "$DATA"/hdm05/*.c3d; do
        [ -f "$f" ] && echo "$f"
    done
}
num() { # num FILE KEY -> value of "KEY: value" from a track summary
    sed -n "s/^$2: //p" "$1" | head -n 1
}
row_line() { # name "recording" "init": one table row from $E/name.txt
    hoof=$(num "$E/$1.txt" hoof_error_mean_m); [ -n "$hoof" ] || hoof="-"
    echo "| $1 | $2 | $3 | $(num "$E/$1.txt" labeling_accuracy) | $(num "$E/$1.txt" labeled_fraction) | $(num "$E/$1.txt" swaps) | $(num "$E/$1.txt" joint_error_mean_m) | $hoof | $(num "$E/$1.txt" lost_events) | $(num "$E/$1.txt" lambda50_mean) | $(num "$E/$1.txt" joint_accel_mean_mps2) |"
}
mean_seven() { # SUFFIX: mean joint error of the seven human evaluation rows (name SUFFIX.txt)
    for n in human_mixed_5min human_mixed_5min_4101 human_mixed_5min_4102 human_mixed_5min_4103 human_mixed_5min_4104 human_mixed_5min_4105 human_walk; do
        num "$E/$n$1.txt" joint_error_mean_m
    done | awk '{s+=$1; n++; if ($1 <= 0.02) k++} END {printf "%.4f m, %d of %d within 2 cm", s/n, k, n}'
}
row_synth() { # name model motion seconds seed init [extra track args]
    name=$1; model=$2; motion=$3; secs=$4; seed=$5; init=$6; shift 6
    "$S" synth --model "$model" --motion "$motion" --seconds "$secs" --seed "$seed" \
        --out "$E/$name.c3d" --truth "$E/$name.csv" --sidecar "$E/$name.side.json" >/dev/null 2>&1
    "$S" track --model "$model" --init "$init" --in "$E/$name.c3d" --truth "$E/$name.csv" \
        --report "$E/$name.json" "$@" > "$E/$name.txt"
    row_line "$name" "$model $motion ${secs}s seed $seed" "$init${*:+ $*}"
}
row_again() { # source-row-name "recording" init: track an earlier row's recording again with another start
    src=$1; rec=$2; init=$3; name="${src}_$init"
    "$S" track --model human --init "$init" --in "$E/$src.c3d" --truth "$E/$src.csv" \
        --report "$E/$name.json" > "$E/$name.txt"
    row_line "$name" "$rec" "$init"
}
{
echo "### Synthetic recordings (generator defaults: 5 % occlusion, 0.5 ghosts/frame, 0.5 mm noise, wobble, coat shift)"
echo
echo "Command per row: \`skeltrack synth --model M --motion MOTION --seconds S --seed N --out R.c3d --truth T.csv\`, then"
echo "\`skeltrack track --model M --init INIT --in R.c3d --truth T.csv --report R.json\`. Joint errors count from one second after the start."
echo
echo "| case | recording | init | labeling acc. | labeled | swaps | mean joint err (m) | mean hoof err (m) | lost | lambda_50 mean (m^2) | mean joint accel (m/s^2) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
row_synth human_mixed_5min human mixed 300 4001 tpose
row_synth human_mixed_5min_free human mixed 300 4001 tpose --no-init-hold
for s in 4101 4102 4103 4104 4105; do
    row_synth human_mixed_5min_$s human mixed 300 $s tpose
done
row_synth human_walk human walk 60 4002 tpose
row_synth human_walk_free human walk 60 4002 tpose --no-init-hold
# the same seven human recordings from the pose-database start (build/posedb/human.skdb)
row_again human_mixed_5min "human mixed 300s seed 4001" posedb
for s in 4101 4102 4103 4104 4105; do
    row_again human_mixed_5min_$s "human mixed 300s seed $s" posedb
done
row_again human_walk "human walk 60s seed 4002" posedb
row_synth human_walk_oracle human walk 60 4002 oracle
row_synth sheep_mixed sheep mixed 60 4003 oracle
row_synth sheep_walk sheep walk 60 4004 oracle
row_synth sheep_trot sheep trot 60 4005 oracle
row_synth sheep_graze sheep graze 60 4006 oracle
echo
# the human joint-error target over every standing-start evaluation row
echo "Human standing start (default), mean joint error over the seven evaluation recordings (4001, 4101-4105 mixed 5 min, 4002 walk): $(mean_seven "")."
echo
echo "Human pose-database start (\`--init posedb\`, build/posedb/human.skdb), the same seven: $(mean_seven _posedb)."
echo
echo "### The update step against --no-update (same recordings)"
echo
echo "| recording | start | lambda_50 mean, update / no-update | ratio | mean joint accel (m/s^2), update / no-update | ratio | labeling acc. update / no-update |"
echo "|---|---|---|---|---|---|---|"
for c in "human walk 60 4002 tpose" "human mixed 300 4001 tpose" "human walk 60 4002 oracle" "sheep walk 60 4004 oracle" "sheep mixed 60 4003 oracle"; do
    set -- $c
    n="upd_$1_$2_$3"
    [ -f "$E/${n}.c3d" ] || "$S" synth --model "$1" --motion "$2" --seconds "$3" --seed "$4" --out "$E/$n.c3d" --truth "$E/$n.csv" --sidecar "$E/$n.side.json" >/dev/null 2>&1
    "$S" track --model "$1" --init "$5" --in "$E/$n.c3d" --truth "$E/$n.csv" > "$E/$n.on.txt"
    "$S" track --model "$1" --init "$5" --in "$E/$n.c3d" --truth "$E/$n.csv" --no-update > "$E/$n.off.txt"
    l1=$(num "$E/$n.on.txt" lambda50_mean); l0=$(num "$E/$n.off.txt" lambda50_mean)
    a1=$(num "$E/$n.on.txt" joint_accel_mean_mps2); a0=$(num "$E/$n.off.txt" joint_accel_mean_mps2)
    echo "| $1 $2 ${3}s seed $4 | $5 | $l1 / $l0 | $(awk -v a="$l1" -v b="$l0" 'BEGIN{printf "%.3f", a/b}') | $a1 / $a0 | $(awk -v a="$a1" -v b="$a0" 'BEGIN{printf "%.3f", a/b}') | $(num "$E/$n.on.txt" labeling_accuracy) / $(num "$E/$n.off.txt" labeling_accuracy) |"
done
echo
echo "### Real recordings (../shared/data), labels dropped and every frame shuffled"
echo
echo "Command per row: \`skeltrack track --model human --init tpose --in FILE --report R.json\` (the mouse: \`--model models/mouse.model --in-extra ..._unidentified.trc\`)."
echo "A recording whose subject does not start standing waits for a start the standing method accepts (init frame -1: none)."
echo
echo "Travel: 0.2-s windows in which the pelvis moves faster than 0.3 m/s, and of them those in which the skeleton faces away from its"
echo "travel ((l_hip - r_hip) x up) / its feet (ankle -> toe) point away from it: a skeleton or a foot turned round labels its markers as"
echo "well as the right one. Subjects can walk backwards; in a walking trial these counts are start errors."
echo
echo "| file | markers | frames | init frame | labeling acc. | labeled | swaps | lost | travel: windows / facing away / feet away | step p50 (us) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
if [ -d "$DATA" ]; then
    for f in $(real_files); do
        b=$(basename "$f")
        if "$S" track --model human --init tpose --in "$f" --report "$E/real_$b.json" > "$E/real_$b.txt" 2> "$E/real_$b.err"; then
            mk=$("$S" info "$f" | sed -n 's/^markers: //p')
            echo "| $b | $mk | $(num "$E/real_$b.txt" frames) | $(num "$E/real_$b.txt" init_frame) | $(num "$E/real_$b.txt" labeling_accuracy) | $(num "$E/real_$b.txt" labeled_fraction) | $(num "$E/real_$b.txt" swaps) | $(num "$E/real_$b.txt" lost_events) | $(num "$E/real_$b.txt" travel_windows) / $(num "$E/real_$b.txt" travel_facing_backward) / $(num "$E/real_$b.txt" travel_feet_backward) | $(num "$E/real_$b.txt" step_p50_us) |"
        else
            echo "| $b | | | failed: $(head -n 1 "$E/real_$b.err") | | | | | | |"
        fi
    done
    m="$DATA/mouse/MOS1aD_S2_M5_MC2_T2_TRM_5MMIN_E_labeled.trc"
    if [ -f "$m" ]; then
        "$S" track --model models/mouse.model --init tpose --in "$m" --in-extra "$DATA/mouse/MOS1aD_S2_M5_MC2_T2_TRM_5MMIN_E_unidentified.trc" \
            --report "$E/real_mouse.json" > "$E/real_mouse.txt" 2>&1 || true
        echo "| mouse labeled + unidentified clutter | 11 | $(num "$E/real_mouse.txt" frames) | $(num "$E/real_mouse.txt" init_frame) | $(num "$E/real_mouse.txt" labeling_accuracy) | $(num "$E/real_mouse.txt" labeled_fraction) | $(num "$E/real_mouse.txt" swaps) | $(num "$E/real_mouse.txt" lost_events) | - | $(num "$E/real_mouse.txt" step_p50_us) |"
    fi
else
    echo "| (../shared/data absent: skipped) | | | | | | | | | |"
fi
echo
echo "### Real recordings over six shuffle seeds"
echo
echo "The table above is one frame order per recording (\`--seed 1\`, the default). The order of the points in a frame changes the"
echo "rounding of sums and the order of near-ties, and on the fast or sparse real recordings that moves labeling by several points."
echo "Command per cell: the row above with \`--seed N\`, N = 1..6; mean, population standard deviation, lowest and highest accuracy."
echo
echo "| file | mean acc. | sd | lowest | highest | mean labeled |"
echo "|---|---|---|---|---|---|"
if [ -d "$DATA" ]; then
    for f in $(real_files); do
        b=$(basename "$f")
        case $b in *2players*) continue ;; esac
        for sd in 1 2 3 4 5 6; do
            "$S" track --model human --init tpose --in "$f" --seed "$sd" > "$E/seed_${sd}_$b.txt" 2>/dev/null || true
        done
        for sd in 1 2 3 4 5 6; do
            echo "$(num "$E/seed_${sd}_$b.txt" labeling_accuracy) $(num "$E/seed_${sd}_$b.txt" labeled_fraction)"
        done | awk -v b="$b" 'NF == 2 { n++; s += $1; q += $1 * $1; l += $2; if (n == 1 || $1 < lo) lo = $1; if (n == 1 || $1 > hi) hi = $1 }
            END { if (n > 0) { m = s / n; v = q / n - m * m; if (v < 0) v = 0; printf "| %s | %.5f | %.5f | %.5f | %.5f | %.5f |\n", b, m, sqrt(v), lo, hi, l / n } else printf "| %s | failed | | | | |\n", b }'
    done
else
    echo "| (../shared/data absent: skipped) | | | | | |"
fi
} > "$E/section.md"
cat "$E/section.md"
if [ -f docs/results.md ] && grep -q '<!-- eval:begin -->' docs/results.md; then
    awk -v sec="$E/section.md" '
        /<!-- eval:begin -->/ { print; while ((getline line < sec) > 0) print line; skip = 1; next }
        /<!-- eval:end -->/ { skip = 0 }
        !skip { print }' docs/results.md > "$E/results.md.new"
    mv "$E/results.md.new" docs/results.md
    echo "eval: docs/results.md updated"
fi
