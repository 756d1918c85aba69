#!/bin/sh
# make demo: the embedded default the paper is about. A synthetic sheep
# (300 Hz, 30 s, 36 freely placed markers; its activities from seed 11 of
# the generator's mixed schedule: standing, then walking and grazing;
# occlusions, ghosts and marker shift at the generator's defaults) is
# written, its labels are dropped, and it is started by the k-means
# initialization (paper IV-B) and tracked from its first frames. Outputs stay
# under build/demo/.
set -eu
B=${BUILD:-build}
D="$B/demo"
mkdir -p "$D"
"$B/skeltrack" synth --model sheep --motion mixed --seconds 30 --seed 11 \
    --out "$D/recording.c3d" --truth "$D/truth.csv" --sidecar "$D/recording.json"
"$B/skeltrack" track --model sheep --init kmeans --in "$D/recording.c3d" --truth "$D/truth.csv" \
    --out "$D/labeled.c3d" --bvh "$D/skeleton.bvh" --joints "$D/joints.csv" --report "$D/REPORT.json" \
    > "$D/summary.txt"
echo
echo "demo: sheep, 300 Hz, 36 freely placed markers, k-means start, standing, walking and grazing"
grep -E '^(init_frame|labeling_accuracy|labeled_fraction|swaps|joint_error_mean_m|hoof_error_mean_m|lost_events|frames_per_s):' \
    "$D/summary.txt" | sed 's/^/  /'
echo "outputs: $D/{recording.c3d,truth.csv,labeled.c3d,skeleton.bvh,joints.csv,REPORT.json}"
