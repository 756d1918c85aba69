/*
 * cmd_synth.c - `skeltrack synth`: a synthetic recording with ground truth
 * (see synth.h and docs/synthetic.md).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "rec.h"
#include "synth.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: skeltrack synth --model sheep|human|FILE --seconds S [options] --out REC.c3d|.trc\n"
            "                       [--truth TRUTH.csv] [--truth-pose POSE.csv] [--sidecar REC.json]\n"
            "  --rate HZ         frame rate (sheep 300, human 100)\n"
            "  --seed N          seed of every random choice (default 1)\n"
            "  --motion NAME     sheep: mixed stand walk trot turn graze headup headshake stopstart\n"
            "                    human: mixed tpose apose stand walk sit jump arms (default mixed)\n"
            "                    other quadruped model files: mixed walk trot bound stand (a\n"
            "                    generic gait on a treadmill, docs/synthetic.md)\n"
            "  --motion-bvh FILE drive the human model from a BVH capture (CMU skeleton)\n"
            "  --height M        subject height (default: model height +-15 %% from the seed)\n"
            "  --markers K       markers freely placed (sheep 36, human 41)\n"
            "  --landmarks       the human's markers on the 39 anatomical landmarks of a\n"
            "                    full-body protocol (Plug-in Gait names), not freely placed\n"
            "  --noise-mm X      measurement noise sigma per axis (0.5)\n"
            "  --wobble-mm X     soft-tissue wobble amplitude, average segment (4)\n"
            "  --shift-mm X      largest slow marker shift on the coat (20)\n"
            "  --girth F         the subject's build: markers F segment radii off the bone, a\n"
            "                    stockier (F > 1) or slimmer subject than the model (1)\n"
            "  --wrist-deg A     human: the wrists move, hand flexion +-A deg with deviation,\n"
            "                    twist and forearm twist (0: rigid hands, the default)\n"
            "  --pairs-mm D      human: each foot's and hand's second marker D mm from its\n"
            "                    first, as on LED suits and marker clusters (0: free, the default)\n"
            "  --occlusion F     fraction of occluded marker samples (0.05)\n"
            "  --ghosts G        mean ghost points per frame (0.5)\n"
            "  --merge-mm X      markers closer than this are reported as one (5; 0 off)\n"
            "  --no-cameras      no barn camera visibility (random gaps only)\n"
            "  --quiet           no summary line on stderr\n"
            "  --picture F.svg   side view of one frame; --picture-frame N (default middle)\n"
            "The sidecar (REC.json next to --out unless --sidecar) holds every parameter, the\n"
            "marker-to-segment map and the artifact statistics produced.\n");
}

/* Options that take a value (a trailing one without it is reported as such;
 * anything else is an unknown option). */
static int takes_value(const char *a)
{
    static const char *const valued[] = {"--model",  "--motion",   "--motion-bvh", "--out",      "--truth",
                                         "--truth-pose", "--sidecar", "--picture",   "--seconds",  "--rate",
                                         "--seed",   "--height",   "--markers",    "--noise-mm", "--wobble-mm",
                                         "--shift-mm", "--girth", "--wrist-deg", "--pairs-mm", "--occlusion", "--ghosts",  "--merge-mm", "--picture-frame"};
    size_t k;
    for (k = 0; k < sizeof valued / sizeof valued[0]; k++) {
        if (strcmp(a, valued[k]) == 0) {
            return 1;
        }
    }
    return 0;
}

static int num_arg(const char *opt, const char *s, double *v)
{
    char *e;
    errno = 0;
    *v = strtod(s, &e);
    if (e == s || *e != '\0' || errno != 0) {
        cli_error("synth: %s needs a number, got '%s'", opt, s);
        return -1;
    }
    return 0;
}

int cmd_synth(int argc, char **argv)
{
    synth_params_t p;
    synth_result_t r;
    const char *out = NULL, *truth = NULL, *pose = NULL, *sidecar = NULL, *picture = NULL;
    char side_buf[SYNTH_PATH_LEN + 8];
    long pic_frame = -1;
    char err[512];
    int i;
    int have_model = 0;
    int have_seconds = 0;
    int quiet = 0;
    int rc = 0;

    synth_params_default(&p, "sheep");
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        double d;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        }
        if (strcmp(a, "--landmarks") == 0) {
            p.landmarks = 1;
            continue;
        }
        if (strcmp(a, "--no-cameras") == 0) {
            p.cameras = 0;
            continue;
        }
        if (strcmp(a, "--quiet") == 0) {
            quiet = 1;
            continue;
        }
        if (!takes_value(a)) {
            cli_error("synth: unknown option '%s' (try --help)", a);
            return 2;
        }
        if (v == NULL) {
            cli_error("synth: %s needs a value (try --help)", a);
            return 2;
        }
        i++;
        if (strcmp(a, "--model") == 0) {
            snprintf(p.model, sizeof p.model, "%s", v);
            have_model = 1;
        } else if (strcmp(a, "--motion") == 0) {
            snprintf(p.motion, sizeof p.motion, "%s", v);
        } else if (strcmp(a, "--motion-bvh") == 0) {
            snprintf(p.motion_bvh, sizeof p.motion_bvh, "%s", v);
        } else if (strcmp(a, "--out") == 0) {
            out = v;
        } else if (strcmp(a, "--truth") == 0) {
            truth = v;
        } else if (strcmp(a, "--truth-pose") == 0) {
            pose = v;
        } else if (strcmp(a, "--sidecar") == 0) {
            sidecar = v;
        } else if (strcmp(a, "--picture") == 0) {
            picture = v;
        } else {
            if (num_arg(a, v, &d) != 0) {
                return 1;
            }
            if (strcmp(a, "--seconds") == 0) {
                p.seconds = d;
                have_seconds = 1;
            } else if (strcmp(a, "--rate") == 0) {
                if (!(d > 0.0)) {
                    cli_error("synth: --rate must be positive");
                    return 1;
                }
                p.rate_hz = d;
            } else if (strcmp(a, "--seed") == 0) {
                if (d < 0.0 || d > 1.8e19) {
                    cli_error("synth: --seed must be a non-negative integer");
                    return 1;
                }
                p.seed = (uint64_t)strtoull(v, NULL, 10);
            } else if (strcmp(a, "--height") == 0) {
                if (!(d > 0.0)) {
                    cli_error("synth: --height must be positive");
                    return 1;
                }
                p.height_m = d;
            } else if (strcmp(a, "--markers") == 0) {
                if (d < 0.0 || d > 100000.0) {
                    cli_error("synth: --markers must be in [1, 256]");
                    return 1;
                }
                p.n_markers = (int)d;
            } else if (strcmp(a, "--noise-mm") == 0) {
                p.noise_mm = d;
            } else if (strcmp(a, "--wobble-mm") == 0) {
                p.wobble_mm = d;
            } else if (strcmp(a, "--girth") == 0) {
                p.girth = d;
            } else if (strcmp(a, "--wrist-deg") == 0) {
                p.wrist_deg = d;
            } else if (strcmp(a, "--pairs-mm") == 0) {
                p.pairs_mm = d;
            } else if (strcmp(a, "--shift-mm") == 0) {
                p.shift_mm = d;
            } else if (strcmp(a, "--occlusion") == 0) {
                p.occlusion = d;
            } else if (strcmp(a, "--ghosts") == 0) {
                p.ghosts = d;
            } else if (strcmp(a, "--merge-mm") == 0) {
                p.merge_mm = d;
            } else if (strcmp(a, "--picture-frame") == 0) {
                pic_frame = (long)d;
                if (d < 0.0) {
                    cli_error("synth: --picture-frame must be >= 0");
                    return 1;
                }
            } else {
                cli_error("synth: unknown option '%s' (try --help)", a);
                return 2;
            }
        }
    }
    if (!have_model) {
        cli_error("synth: --model is required (sheep, human or a model file)");
        return 2;
    }
    if (!have_seconds) {
        cli_error("synth: --seconds is required (the length of the recording)");
        return 2;
    }
    if (out == NULL && truth == NULL && picture == NULL) {
        cli_error("synth: nothing to write (give --out, --truth or --picture)");
        return 2;
    }
    if (synth_run(&p, &r, err, sizeof err) != 0) {
        cli_error("synth: %s", err);
        return 1;
    }
    if (out != NULL) {
        if (rec_write_any(out, &r.rec, err, sizeof err) != 0) {
            cli_error("synth: %s", err);
            rc = 1;
        }
        if (rc == 0 && sidecar == NULL) {
            const char *dot = strrchr(out, '.');
            const char *sl = strrchr(out, '/');
            size_t n = (dot != NULL && (sl == NULL || dot > sl)) ? (size_t)(dot - out) : strlen(out);
            if (n > SYNTH_PATH_LEN) {
                n = SYNTH_PATH_LEN;
            }
            snprintf(side_buf, sizeof side_buf, "%.*s.json", (int)n, out);
            sidecar = side_buf;
        }
    }
    if (rc == 0 && truth != NULL && synth_write_truth(&r, truth, err, sizeof err) != 0) {
        cli_error("synth: %s", err);
        rc = 1;
    }
    if (rc == 0 && pose != NULL && synth_write_pose(&r, pose, err, sizeof err) != 0) {
        cli_error("synth: %s", err);
        rc = 1;
    }
    if (rc == 0 && sidecar != NULL && synth_write_sidecar(&r, sidecar, out, err, sizeof err) != 0) {
        cli_error("synth: %s", err);
        rc = 1;
    }
    if (rc == 0 && picture != NULL &&
        synth_write_picture(&r, pic_frame >= 0 ? pic_frame : r.n_frames / 2, picture, err, sizeof err) != 0) {
        cli_error("synth: %s", err);
        rc = 1;
    }
    if (rc == 0 && !quiet) {
        const synth_stats_t *s = &r.stats;
        fprintf(stderr,
                "synth: %s %s, %ld frames at %g Hz, %d markers + %d ghost slots, height %.3f m; "
                "occluded %.2f %% (camera layout %.2f %%), ghosts %.2f/frame, merged %ld, "
                "max shift %.1f mm, foot slide %.1f mm/s\n",
                r.model.name, r.params.motion, r.n_frames, r.rate_hz, r.n_markers, r.n_ghost_slots,
                s->subject_height_m, 100.0 * s->occluded_fraction, 100.0 * s->occluded_geometric,
                s->ghosts_per_frame, s->merged_count, 1000.0 * s->max_shift_m, s->foot_slide_mm_s);
    }
    synth_result_free(&r);
    return rc;
}
