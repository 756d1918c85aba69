#!/bin/sh
# make bench: measure on this machine and draw the figures. Writes
# build/bench/results.json, the generated section of docs/results.md (between
# the bench markers) and the figures of docs/figures/ (docs/figures.md says
# what each shows). Reports; never fails on a time: a measurement or figure
# that cannot be made is listed under "Not measured this time" in the section
# and the rest goes on (a generator or tracker run that fails stops it: that
# is a bug, not a measurement).
#
# Seeds 9000-9004 are kept for benchmarking (tuning and make eval use others).
# The pose databases of the posedb start rows ($BUILD/bench/posedb_*.skdb,
# seeds 601-607) come from `make bench-posedb`, a prerequisite of `make bench`.
set -eu
B=${BUILD:-build}
S="$B/skeltrack"
O="$B/bench"
FIG=docs/figures
mkdir -p "$O" "$FIG"
t_start=$(date +%s)
say() { echo "bench: $*"; }
num() { # num FILE KEY -> value of "KEY: value"
    sed -n "s/^$2: //p" "$1" | head -n 1
}
: > "$O/problems.txt"
: > "$O/synth.log"
problem() { echo "- $*" >> "$O/problems.txt"; echo "bench: $*" >&2; }

# ---- instructions per frame (callgrind: stable on a noisy machine) ----------
# One case per run (`bench --only KEY`): the main sheep and human cases over
# 10 s, each point of the markers and segments sweeps over 3 s.
IPF="$O/ipf.txt"
: > "$IPF"
if command -v valgrind >/dev/null 2>&1; then
    say "instructions per frame (callgrind, about 3 minutes)"
    for key in sheep human markers:12 markers:24 markers:36 markers:48 markers:64 segments:17 segments:20 segments:24; do
        secs=3
        case $key in sheep | human) secs=10 ;; esac
        f=$(echo "$key" | tr : _)
        if valgrind --tool=callgrind --callgrind-out-file="$O/callgrind.$f.out" \
            --toggle-collect=sk_tracker_step "$S" bench --only "$key" --seconds "$secs" \
            >"$O/callgrind.$f.txt" 2>"$O/callgrind.$f.log"; then
            IR=$(grep -E '^summary:' "$O/callgrind.$f.out" 2>/dev/null | awk '{print $2}')
            NF=$(num "$O/callgrind.$f.txt" stepped_frames)
            if [ -n "${IR:-}" ] && [ -n "${NF:-}" ] && [ "$NF" -gt 0 ]; then
                v=$(awk -v ir="$IR" -v n="$NF" 'BEGIN { printf "%.0f", ir / n }')
                echo "$key $v" >> "$IPF"
                say "  $key: $v instructions per frame ($IR over $NF frames)"
            fi
        else
            problem "callgrind run of $key failed (see $O/callgrind.$f.log)"
        fi
        rm -f "$O/callgrind.$f.out"
    done
else
    problem "valgrind not installed: no instruction counts"
fi

# ---- step timing, sweeps, starts --------------------------------------------
# The pose-database start is timed with each database of `make bench-posedb`
# (about 10k, 34k and 170k poses; 20 starts each, about 30 s in all).
PDB_ARGS=""
PDB_LIST=""
for k in 10k 34k 168k; do
    db="$O/posedb_$k.skdb"
    if [ -f "$db" ]; then
        PDB_ARGS="$PDB_ARGS --posedb $db"
        PDB_LIST="$PDB_LIST $db"
    else
        problem "pose database $db missing (make BUILD=$B bench-posedb builds it): no posedb row for it"
    fi
done
say "tracker step timing, markers and segments sweeps, starts (about a minute and a half)"
t_bench=$(date +%s)
# shellcheck disable=SC2086 # PDB_ARGS: words by design (paths without spaces)
"$S" bench --seconds 20 --ipf-file "$IPF" --json "$O/results.json" --md "$O/tracker.md" $PDB_ARGS
say "  skeltrack bench: $(($(date +%s) - t_bench)) s"
if grep -q "databases not measured" "$O/tracker.md"; then
    problem "a pose database could not be timed (skeltrack bench printed why)"
fi
cat "$O/tracker.md"

# ---- recordings behind the figures ------------------------------------------
say "recordings for the figures"
H="$O/human_walk"
"$S" synth --model human --motion walk --seconds 20 --seed 9003 --out "$H.c3d" --truth "$H.truth.csv" >/dev/null 2>>"$O/synth.log"
# paper Figs. 3 and 4: the standing (T-pose) start, update step on and off
"$S" track --model human --init tpose --in "$H.c3d" --truth "$H.truth.csv" --out "$H.labeled.c3d" \
    --joints "$H.joints.csv" --frame-log "$H.frames.csv" --report "$H.report.json" > "$H.on.txt"
"$S" track --model human --init tpose --in "$H.c3d" --truth "$H.truth.csv" --no-update \
    --joints "$H.noupd.joints.csv" --frame-log "$H.noupd.frames.csv" --report "$H.noupd.report.json" > "$H.off.txt"
SH="$O/sheep_walk"
"$S" synth --model sheep --motion walk --seconds 10 --seed 9001 --out "$SH.c3d" --truth "$SH.truth.csv" >/dev/null 2>>"$O/synth.log"
"$S" track --model sheep --init oracle --in "$SH.c3d" --truth "$SH.truth.csv" --out "$SH.labeled.c3d" \
    --joints "$SH.joints.csv" > "$SH.txt"
# Tables I and II: the starts alone, scored against the truth
SM="$O/sheep_mixed"
"$S" synth --model sheep --motion mixed --seconds 30 --seed 9002 --out "$SM.c3d" --truth "$SM.truth.csv" >/dev/null 2>>"$O/synth.log"
say "eval-init: k-means on the sheep (Table II measure)"
"$S" eval-init --model sheep --method kmeans --in "$SM.c3d" --truth "$SM.truth.csv" --every 10 \
    --report "$O/init_kmeans.json" > "$O/init_kmeans.txt" || problem "eval-init kmeans failed"
# Table I: the pose-database start (34,200 poses of make bench-posedb) on the
# human walk, mean distance over all joints, the paper's 5/7/10/15 cm; the
# walk's seed is in no database (its motion is).
say "eval-init: pose-database start on the human (Table I measure)"
if [ -f "$O/posedb_34k.skdb" ]; then
    "$S" eval-init --model human --method posedb --posedb "$O/posedb_34k.skdb" --in "$H.c3d" --truth "$H.truth.csv" \
        --every 20 --report "$O/init_posedb.json" > "$O/init_posedb.txt" || problem "eval-init posedb failed"
else
    problem "no $O/posedb_34k.skdb (make bench-posedb): Table I not measured"
fi

# ---- figures ---------------------------------------------------------------------
say "figures into $FIG/"
plot() { # plot NAME ARGS...: one figure; a failure is reported, not fatal
    name=$1
    shift
    if "$S" plot "$@" -o "$FIG/$name.svg" 2> "$O/plot_$name.err"; then
        echo "  $FIG/$name.svg"
    else
        problem "figure $name: $(head -n 1 "$O/plot_$name.err")"
    fi
}
plot fig1_frame_sheep frame --labeled "$SH.labeled.c3d" --joints "$SH.joints.csv" --model sheep --frame 1500 \
    --title "Sheep: markers and the solved skeleton (paper Fig. 1)"
plot fig1_frame_human frame --labeled "$H.labeled.c3d" --joints "$H.joints.csv" --model human --frame 1000 \
    --title "Human: markers and the solved skeleton (paper Fig. 1)"
plot fig3_lambda50 lambda --in "$H.frames.csv" --label "update step on (skeltrack)" \
    --in "$H.noupd.frames.csv" --label "update step off (Meyer et al.)" \
    --title "Optimization error over time, human walk, T-pose start (paper Fig. 3)"
plot fig4_velocity velocity --joint l_elbow --in "$H.joints.csv" --label "update step on (skeltrack)" \
    --in "$H.noupd.joints.csv" --label "update step off (Meyer et al.)" --from 2 --to 8 \
    --title "Velocity of the left elbow, human walk (paper Fig. 4)"
plot table2_kmeans init --report "$O/init_kmeans.json" --paper table2 \
    --title "K-means start on the sheep against the paper's Table II"
plot table1_start init --report "$O/init_posedb.json" --paper table1 \
    --title "Pose-database start (34,200 poses) on the human against the paper's Table I"
plot bench_markers bench --in "$O/results.json" --x markers
plot bench_segments bench --in "$O/results.json" --x segments

# ---- the viewer -------------------------------------------------------------------
if "$S" view "$H.c3d" "$H.labeled.c3d" "$H.joints.csv" -o "$O/view.html" > "$O/view.txt" 2>&1; then
    say "viewer page: $O/view.html ($(num "$O/view.txt" bytes) bytes)"
else
    problem "view: $(head -n 1 "$O/view.txt")"
fi

# ---- the section of docs/results.md -------------------------------------------------
pct() { # pct FILE COLUMN -> the COLUMN-th percentage of eval-init's "percent" row
    awk -v c="$2" '$1 == "percent" { print $(c + 1) }' "$1"
}
elapsed=$(($(date +%s) - t_start))
{
    echo "Generated by \`make bench\` on $(date -u +%Y-%m-%d) ($(nproc) cores, $(uname -m)) in ${elapsed} s."
    echo "Wall-clock times come from a shared machine and are noisy (the p99 and max columns most);"
    echo "the callgrind instruction counts are the stable measure. All figures: \`build/bench/results.json\`."
    echo
    cat "$O/tracker.md"
    if [ -n "$PDB_LIST" ]; then
        echo
        echo "Pose databases (\`make bench-posedb\`; cached in \`$O/\`, rebuilt only with the binary; synthetic human motion without thinning, deterministic; the timed recording's seed 9003 is in none of them):"
        echo
        for db in $PDB_LIST; do
            echo "- \`$(basename "$db")\`: \`$(head -n 1 "$db.txt" 2>/dev/null)\` (built in $(num "$db.txt" build_s 2>/dev/null) s)"
        done
    fi
    echo
    echo "### Figures"
    echo
    echo "Drawn by \`skeltrack plot\` from the files above ([figures.md](figures.md) explains each and its command)."
    echo
    echo "| figure | what |"
    echo "|---|---|"
    echo "| ![sheep frame](figures/fig1_frame_sheep.svg) | Fig. 1: one sheep frame (walk, seed 9001, frame 1500), markers coloured by tracker label and the solved skeleton, side and top view |"
    echo "| ![human frame](figures/fig1_frame_human.svg) | Fig. 1: one human frame (walk, seed 9003, frame 1000) |"
    echo "| ![lambda_50](figures/fig3_lambda50.svg) | Fig. 3: lambda_50 over time, human walk, T-pose start, update step on and off: mean $(num "$H.on.txt" lambda50_mean) / $(num "$H.off.txt" lambda50_mean) m^2 |"
    echo "| ![velocity](figures/fig4_velocity.svg) | Fig. 4: speed of the left elbow, update on and off; mean joint acceleration $(num "$H.on.txt" joint_accel_mean_mps2) / $(num "$H.off.txt" joint_accel_mean_mps2) m/s^2 (all joints, whole run) |"
    echo "| ![Table II](figures/table2_kmeans.svg) | Table II: k-means start, sheep mixed 30 s seed 9002, every 10th frame: $(pct "$O/init_kmeans.txt" 2) / $(pct "$O/init_kmeans.txt" 3) / $(pct "$O/init_kmeans.txt" 4) / $(pct "$O/init_kmeans.txt" 5) within 3/5/7/10 cm (paper 13.87 / 48.27 / 60.95 / 80.67 %) |"
    echo "| ![Table I](figures/table1_start.svg) | Table I: pose-database start (34,200 synthetic poses, make bench-posedb), human walk 20 s seed 9003 (its motion, not its seed, is in the database), every 20th frame, mean distance over all joints: $(pct "$O/init_posedb.txt" 2) / $(pct "$O/init_posedb.txt" 3) / $(pct "$O/init_posedb.txt" 4) / $(pct "$O/init_posedb.txt" 5) within 5/7/10/15 cm (paper 22.33 / 54.37 / 81.55 / 89.32 %; motions missing from the database: docs/posedb.md) |"
    echo "| ![markers](figures/bench_markers.svg) | step cost against markers (table above) |"
    echo "| ![segments](figures/bench_segments.svg) | step cost against segments (table above) |"
    echo
    echo "The viewer: \`skeltrack view build/bench/human_walk.c3d build/bench/human_walk.labeled.c3d build/bench/human_walk.joints.csv -o build/bench/view.html\`"
    echo "(one self-contained HTML page, $(num "$O/view.txt" frames_in_page) frames; not kept in docs/ for its size)."
    if [ -s "$O/problems.txt" ]; then
        echo
        echo "Not measured this time:"
        echo
        cat "$O/problems.txt"
    fi
} > "$O/section.md"
if [ -f docs/results.md ] && grep -q '<!-- bench:begin -->' docs/results.md; then
    awk -v sec="$O/section.md" '
        /<!-- bench:begin -->/ { print; while ((getline line < sec) > 0) print line; skip = 1; next }
        /<!-- bench:end -->/ { skip = 0 }
        !skip { print }' docs/results.md > "$O/results.md.new"
    mv "$O/results.md.new" docs/results.md
    say "docs/results.md updated"
fi
say "done in ${elapsed} s"
