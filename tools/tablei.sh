#!/usr/bin/env bash
# tools/tablei.sh - the paper's Table I protocol for the pose-database start
# (docs/posedb.md section 6; paper IV-A): one database built from recordings,
# test frames chosen from those same recordings, and for every test frame the
# database used WITHOUT the poses of that frame's recording within +-2 s of it.
# The exclusion is a host-side filter (posedb build --index, eval-init
# --index/--exclude-source): the database is built once.
#
#   tools/tablei.sh human    synthetic motions (8) x SEEDS x SECONDS + 131_01.bvh
#                            retargeted + every human recording of $DATA tracked by
#                            skeltrack (track --joints, TRUTH below, then --from-joints:
#                            the paper's "skeleton configurations created with the
#                            tracking method ... regarded as ground truth")
#   tools/tablei.sh sheep    synthetic sheep motions (9) x SEEDS x SECONDS, tracked by
#                            skeltrack from a k-means start (track --init kmeans --joints),
#                            the database from the tracked joints; truth = synthetic truth
#
# Environment (defaults in brackets):
#   S [build/skeltrack]  OUT [build/tablei/<model>]  DATA [../shared/data]
#   SEEDS [human 750-759, sheep 750-752]  SEC [human 20, sheep 10] (seconds a recording)
#   STRIDE [1] keep every STRIDE-th pose (5: the paper's "every fifth")
#   PARTS [synthetic bvh real] which test frames to evaluate
#   OWN [1] also the diagnostic of the real frames with a database of their own
#         recording only (test pose included): frames_s*.txt.own
#   WINDOW [1] eval-init --window: candidates tracked over this many frames (paper IV-A)
#   EXCL [2] seconds either side of a test frame left out of its recording
#   DBREAL [1] 0: leave the tracked real recordings out of the database (synthetic
#         motion and the BVH only); their frames are still test frames
#   SAMPLE [strata] which test frames: `strata` = the fixed frames below, per class;
#         `paper` = the paper's "103 arbitrary chosen initial frames out of the 170 000":
#         NSAMPLE [206] poses drawn uniformly without replacement from the whole
#         stride-1 database (Park-Miller generator, SAMPLE_SEED [1]), each evaluated at
#         its recording's frame nearest the pose's time; output *_paper.txt
#   TRUTH [best] real recordings: `tpose` = tracked from the standing start (track --init
#         tpose); `best` = tracked twice, from the standing start and from the
#         pose-database start with the default database TRUTH_DB [build/posedb/human.skdb,
#         `make posedb`: synthetic motion + the BVH, no real recording], keeping the track of
#         the lower mean lambda_50 (the paper's choice by the optimization error). The
#         standing start tracks several walking recordings facing backwards (docs/posedb.md).
# Test frames (deterministic): synthetic recordings at 1/4 and 3/4 of their length
# (sheep: 0.15, 0.4, 0.65, 0.9); the BVH recording every 0.5 s; real recordings at
# 1/6, 1/2, 5/6 of their rows with a tracked skeleton.
# Synthetic recordings are read with --up z (synth writes Z up): the automatic up-axis
# detection turns some standing synthetic sheep (seed 752: stand, graze, headup,
# headshake) on their side, and the tracker and the start with them.
# Output: $OUT/frames_sSTRIDE.txt (class, recording, frame, error m or "declined", ms per
# test frame), $OUT/summary_sSTRIDE.txt (the table). Recordings and tracks are cached in
# $OUT/rec (delete it after a change of the tracker or the start).
set -euo pipefail
MODEL=${1:-human}
S=${S:-build/skeltrack}
DATA=${DATA:-../shared/data}
STRIDE=${STRIDE:-1}
EXCL=${EXCL:-2}
TRUTH=${TRUTH:-best}
PARTS=${PARTS:-synthetic bvh real}
WINDOW=${WINDOW:-1}
DBREAL=${DBREAL:-1}
SAMPLE=${SAMPLE:-strata}
NSAMPLE=${NSAMPLE:-206}
SAMPLE_SEED=${SAMPLE_SEED:-1}
case "$SAMPLE" in strata|paper) ;; *) echo "tools/tablei.sh: SAMPLE is strata or paper" >&2; exit 2 ;; esac
TRUTH_DB=${TRUTH_DB:-$(dirname "$S")/posedb/human.skdb}
case "$MODEL" in
human) SEEDS=${SEEDS:-750-759}; SECONDS_=${SEC:-20}
       MOTIONS="tpose apose stand walk sit jump arms mixed" ;;
sheep) SEEDS=${SEEDS:-750-752}; SECONDS_=${SEC:-10}
       MOTIONS="stand walk trot turn graze headup headshake stopstart mixed" ;;
*) echo "usage: tools/tablei.sh human|sheep" >&2; exit 2 ;;
esac
OUT=${OUT:-build/tablei/$MODEL}
S=$(cd "$(dirname "$S")" && pwd)/$(basename "$S")
mkdir -p "$OUT/rec"
seed_list() { # A-B or A,B,...
    local s=$1
    if [[ $s == *-* ]]; then seq "${s%-*}" "${s#*-}"; else tr ',' '\n' <<<"$s"; fi
}
SEEDL=$(seed_list "$SEEDS")
lam() { # mean lambda_50 of a track report (1 when there is none)
    [ -s "$1" ] || { echo 1; return; }
    grep -A1 '"lambda_50"' "$1" | awk -F: '/mean/ { gsub(/[ ,]/, "", $2); print $2; f = 1 } END { if (!f) print 1 }'
}
t_start=$(date +%s)

# ---- recordings ----------------------------------------------------------
for m in $MOTIONS; do for sd in $SEEDL; do
    r=$OUT/rec/synth_${m}_$sd
    [ -s "$r.csv" ] || "$S" synth --model "$MODEL" --motion "$m" --seconds "$SECONDS_" --seed "$sd" \
        --out "$r.c3d" --truth "$r.csv" >/dev/null 2>&1
done; done
SRC_ARGS=()
REAL=()
declare -A REALP
if [ "$MODEL" = human ]; then
    BVH=$DATA/bvh/131_01.bvh
    if [ -f "$BVH" ]; then
        sd=$(head -1 <<<"$SEEDL")
        [ -s "$OUT/rec/bvh.csv" ] || "$S" synth --model human --motion-bvh "$BVH" --seconds 8.2 --seed "$sd" \
            --out "$OUT/rec/bvh.c3d" --truth "$OUT/rec/bvh.csv" >/dev/null 2>&1
        SRC_ARGS+=(--from-bvh "$BVH")
    fi
    : >"$OUT/truth_choice.txt"
    for f in "$DATA"/c3d/*.c3d "$DATA"/hdm05/*.c3d "$DATA"/trc/*.trc; do
        [ -f "$f" ] || continue
        case "$(basename "$f")" in *2players*) continue ;; esac  # two subjects: not one model
        n=$(basename "$f"); n=${n%.*}
        j=$OUT/rec/real_$n.joints.csv
        for st in tpose posedb; do
            [ -s "$OUT/rec/real_$n.$st.json" ] && continue
            a=(--init "$st"); [ "$st" = posedb ] && a+=(--posedb "$TRUTH_DB")
            "$S" track --model human "${a[@]}" --in "$f" --joints "$OUT/rec/real_$n.$st.joints.csv" \
                --report "$OUT/rec/real_$n.$st.json" --quiet >/dev/null 2>&1 || true
        done
        lt=$(lam "$OUT/rec/real_$n.tpose.json"); lp=$(lam "$OUT/rec/real_$n.posedb.json")
        st=tpose
        if [ "$TRUTH" = best ] && awk -v a="$lt" -v b="$lp" 'BEGIN { exit !(b < a) }'; then st=posedb; fi
        [ -s "$OUT/rec/real_$n.$st.joints.csv" ] || continue
        cp "$OUT/rec/real_$n.$st.joints.csv" "$j"
        echo "$n $st lambda50_mean tpose $lt posedb $lp" >>"$OUT/truth_choice.txt"
        [ "$DBREAL" = 1 ] && SRC_ARGS+=(--from-joints "$j")
        REAL+=("$f")
        REALP[$n]=$f
    done
else
    for m in $MOTIONS; do for sd in $SEEDL; do
        r=$OUT/rec/synth_${m}_$sd
        [ -s "$r.joints.csv" ] || "$S" track --model sheep --init kmeans --in "$r.c3d" --joints "$r.joints.csv" \
            --up z --quiet >/dev/null
        SRC_ARGS+=(--from-joints "$r.joints.csv")
    done; done
fi

# ---- the database, once, with its index -----------------------------------
DB=$OUT/db_s$STRIDE.skdb
SYN=(--from-synth "$(tr ' ' ',' <<<"$MOTIONS")" --seeds "$SEEDS" --seconds "$SECONDS_")
[ "$MODEL" = sheep ] && SYN=()
build_db() { # stride
    "$S" posedb build --model "$MODEL" --thin 0 --stride "$1" "${SYN[@]}" "${SRC_ARGS[@]}" \
        --index "$OUT/db_s$1.skdb.csv" --out "$OUT/db_s$1.skdb" --quiet
}
build_db "$STRIDE"
# the paper's sampling draws from the whole (stride-1) database whatever STRIDE is
[ "$SAMPLE" = paper ] && [ "$STRIDE" != 1 ] && build_db 1
NPOSES=$(($(wc -l <"$DB.csv") - 1))
t_db=$(date +%s)

# ---- test frames ----------------------------------------------------------
SUF=; [ "$SAMPLE" = paper ] && SUF=_paper
FR=$OUT/frames_s$STRIDE$SUF.txt
: >"$FR"
: >"$FR.own"
evalf() { # class name rec truth source frames [up axis]
    [[ " $PARTS " == *" $1 "* ]] || return 0
    "$S" eval-init --model "$MODEL" --method posedb --posedb "$DB" --in "$3" --truth "$4" --up "${7:-auto}" \
        --index "$DB.csv" --exclude-source "$5" --exclude-s "$EXCL" --window "$WINDOW" --frames "$6" --per-frame --quiet |
        awk -v c="$1" -v n="$2" '/^frame /{ e = "declined"; ms = "";
            for (i = 1; i < NF; i++) { if ($i == "err") e = $(i+1); if ($i == "ms") ms = $(i+1) }
            print c, n, $2, e, ms }' >>"$FR"
}
nearest_frame() { # csv t_s: the frame (column 1) of the row whose time_s is nearest t_s
    awk -F, -v t="$2" 'NR > 1 { d = $2 - t; if (d < 0) d = -d; if (!f || d < b) { b = d; r = $1; f = 1 } }
        END { if (f) print r }' "$1"
}
if [ "$SAMPLE" = paper ]; then
    # NSAMPLE distinct poses, uniform over the stride-1 index; Park-Miller products
    # stay below 2^53, so the draw is exact and the same under any awk
    awk -F, -v n="$NSAMPLE" -v x="$SAMPLE_SEED" 'BEGIN { N = 0 } NR > 1 { src[N] = $2; t[N] = $3; N++ }
        END { if (n > N) n = N; x = x % 2147483647; if (x < 1) x = 1
              for (k = 0; k < n;) { x = (x * 16807) % 2147483647; i = int(x / 2147483647 * N)
                  if (!(i in u)) { u[i] = 1; print src[i], t[i]; k++ } } }' "$OUT/db_s1.skdb.csv" |
        sort -k1,1 -k2,2g >"$OUT/sample.txt"
    while read -r src; do
        ts=$(awk -v s="$src" '$1 == s { print $2 }' "$OUT/sample.txt")
        case "$src" in
        synth:*) IFS=: read -r _ m sd <<<"$src"; c=synthetic; n="$m:$sd"; rec=$OUT/rec/synth_${m}_$sd.c3d
                 tr_=$OUT/rec/synth_${m}_$sd.csv; up=z ;;
        bvh:*) c=bvh; n=131_01; rec=$OUT/rec/bvh.c3d; tr_=$OUT/rec/bvh.csv; up=z ;;
        joints:synth_*) c=synthetic; n=${src#joints:synth_}; n=${n%.joints.csv}; rec=$OUT/rec/synth_$n.c3d
                  tr_=$OUT/rec/synth_$n.csv; up=z ;;  # sheep: tracked poses, synthetic truth
        joints:*) c=real; n=${src#joints:real_}; n=${n%.joints.csv}; rec=${REALP[$n]:-}
                  tr_=$OUT/rec/real_$n.joints.csv; up=auto ;;
        *) continue ;;
        esac
        [ -n "$rec" ] || continue
        fl=$(for t in $ts; do nearest_frame "$tr_" "$t"; done | paste -sd,)
        evalf "$c" "$n" "$rec" "$tr_" "$src" "$fl" "$up"
    done < <(cut -d' ' -f1 "$OUT/sample.txt" | uniq)
else
# ---- the fixed frames (SAMPLE=strata) ----
for m in $MOTIONS; do for sd in $SEEDL; do
    r=$OUT/rec/synth_${m}_$sd
    nfr=$(($(wc -l <"$r.csv") - 1))
    if [ "$MODEL" = human ]; then
        fl="$((nfr / 4)),$((3 * nfr / 4))"; src="synth:$m:$sd"
    else
        fl="$((nfr * 15 / 100)),$((nfr * 40 / 100)),$((nfr * 65 / 100)),$((nfr * 90 / 100))"
        src="joints:synth_${m}_$sd.joints.csv"
    fi
    evalf synthetic "$m:$sd" "$r.c3d" "$r.csv" "$src" "$fl" z
done; done
if [ "$MODEL" = human ]; then
    if [ -s "$OUT/rec/bvh.csv" ]; then
        nfr=$(($(wc -l <"$OUT/rec/bvh.csv") - 1))
        fl=$(seq 50 50 $((nfr - 1)) | paste -sd,)
        evalf bvh 131_01 "$OUT/rec/bvh.c3d" "$OUT/rec/bvh.csv" "bvh:131_01.bvh" "$fl" z
    fi
    for f in "${REAL[@]}"; do
        n=$(basename "$f"); n=${n%.*}
        j=$OUT/rec/real_$n.joints.csv
        # rows with a tracked skeleton (no nan), then 1/6, 1/2, 5/6 of them
        fl=$(awk -F, 'NR > 1 && $0 !~ /nan/ { print $1 }' "$j" |
             awk '{ v[NR] = $1 } END { if (NR) { a = int(NR/6)+1; b = int(NR/2)+1; c = int(5*NR/6)+1;
                  print v[a] "," v[b] "," v[c] } }')
        [ -n "$fl" ] || continue
        evalf real "$n" "$f" "$j" "joints:real_$n.joints.csv" "$fl"
        # diagnostic: the same frames with a database of this recording's own
        # poses only, the test frame's included: can a start that fits the
        # markers reach the tracked "truth" at all?
        if [ "${OWN:-1}" = 1 ] && [[ " $PARTS " == *" real "* ]]; then
            "$S" posedb build --model human --thin 0 --from-joints "$j" --out "$OUT/own.skdb" --quiet
            "$S" eval-init --model human --method posedb --posedb "$OUT/own.skdb" --in "$f" --truth "$j" \
                --frames "$fl" --per-frame --quiet |
                awk -v n="$n" '/^frame /{ e = "declined"; for (i = 1; i < NF; i++) if ($i == "err") e = $(i+1)
                    print "own", n, $2, e }' >>"$FR.own"
        fi
    done
fi
fi # SAMPLE
t_end=$(date +%s)

# ---- the table ------------------------------------------------------------
{
    echo "Table I protocol, model $MODEL: database $NPOSES poses (stride $STRIDE, $(basename "$DB")),"
    [ "$SAMPLE" = paper ] && echo "test frames: $NSAMPLE poses drawn uniformly from the stride-1 database (seed $SAMPLE_SEED; $OUT/sample.txt)."
    echo "poses of the test frame's recording within +-$EXCL s excluded; seeds $SEEDS, $SECONDS_ s synthetic recordings."
    [ "$MODEL" = human ] && echo "Real recordings: truth = track ($TRUTH; choices in truth_choice.txt)."
    echo "Built in $((t_db - t_start)) s, evaluated in $((t_end - t_db)) s ($(date -u +%F), $(nproc) cores)."
    printf "%-10s %6s %7s %7s %7s %7s %8s %9s %9s\n" source frames "<5cm" "<7cm" "<10cm" "<15cm" declined "ms_med" "ms_max"
    for c in synthetic bvh real total; do
        awk -v c="$c" '$1 == c || c == "total" { n++; if ($4 != "declined") { e = $4 + 0;
                a += e < 0.05; b += e < 0.07; d += e < 0.10; f += e < 0.15 } else x++; print $5 > "/dev/stderr" }
            END { if (n) printf "%-10s %6d %6.2f%% %6.2f%% %6.2f%% %6.2f%% %8d", c, n, 100*a/n, 100*b/n, 100*d/n, 100*f/n, x }' \
            "$FR" 2>"$OUT/.ms" || true
        if [ -s "$OUT/.ms" ]; then
            sort -g "$OUT/.ms" | awk '{ v[NR] = $1 } END { printf " %9.1f %9.1f\n", v[int((NR+1)/2)], v[NR] }'
        fi
    done
    if [ -s "$FR.own" ]; then
        awk '{ n++; e = $4 + 0; if ($4 == "declined") e = 9; a += e < 0.05; d += e < 0.10 }
            END { printf "diagnostic, real frames with a database of their own recording only (test pose included):\n"
                  printf "  %d frames, %.2f%% within 5 cm, %.2f%% within 10 cm (frames_s*.txt.own)\n", n, 100*a/n, 100*d/n }' "$FR.own"
    fi
} | tee "$OUT/summary_s$STRIDE$SUF.txt"
rm -f "$OUT/.ms"
