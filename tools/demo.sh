#!/bin/sh
# make demo: the main job on an embedded default. A synthetic human recording
# (standing start with arms down, then walking; occlusions, ghosts, marker
# shift at the generator's defaults) is written, its labels are dropped, and
# it is tracked from its first frames. Outputs stay under build/demo/.
set -eu
B=${BUILD:-build}
D="$B/demo"
mkdir -p "$D"
"$B/skeltrack" synth --model human --motion walk --seconds 30 --seed 7 \
    --out "$D/recording.c3d" --truth "$D/truth.csv" --sidecar "$D/recording.json"
"$B/skeltrack" track --model human --init tpose --in "$D/recording.c3d" --truth "$D/truth.csv" \
    --out "$D/labeled.c3d" --bvh "$D/skeleton.bvh" --joints "$D/joints.csv" --report "$D/REPORT.json" \
    > "$D/summary.txt"
echo
echo "demo: human, 100 Hz, 41 freely placed markers, standing start, walking"
grep -E '^(labeling_accuracy|labeled_fraction|swaps|joint_error_mean_m|lost_events|frames_per_s):' "$D/summary.txt" |
    sed 's/^/  /'
echo "outputs: $D/{recording.c3d,truth.csv,labeled.c3d,skeleton.bvh,joints.csv,REPORT.json}"
