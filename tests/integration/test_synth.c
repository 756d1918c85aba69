/*
 * test_synth.c - the synthetic recording generator: determinism, truth
 * consistency, produced artifact rates, joint limits, bad options.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh_read.h"
#include "rec.h"
#include "synth.h"
#include "test_data.h"

static int files_equal(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb");
    FILE *fb = fopen(b, "rb");
    int eq = fa != NULL && fb != NULL;
    while (eq) {
        int ca = fgetc(fa);
        int cb = fgetc(fb);
        if (ca != cb) {
            eq = 0;
        }
        if (ca == EOF || cb == EOF) {
            break;
        }
    }
    if (fa != NULL) {
        fclose(fa);
    }
    if (fb != NULL) {
        fclose(fb);
    }
    return eq;
}

static void gen_files(const char *tag, uint64_t seed)
{
    synth_params_t p;
    synth_result_t r;
    char err[256], rec[600], tru[600], side[600];
    synth_params_default(&p, "sheep");
    p.seconds = 3.0;
    p.seed = seed;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    snprintf(rec, sizeof rec, "%s/%s.c3d", td_tmpdir(), tag);
    snprintf(tru, sizeof tru, "%s/%s.csv", td_tmpdir(), tag);
    snprintf(side, sizeof side, "%s/%s.json", td_tmpdir(), tag);
    assert_int_equal(rec_write_any(rec, &r.rec, err, sizeof err), 0);
    assert_int_equal(synth_write_truth(&r, tru, err, sizeof err), 0);
    assert_int_equal(synth_write_sidecar(&r, side, "rec.c3d", err, sizeof err), 0);
    synth_result_free(&r);
}

static void test_same_seed_identical(void **state)
{
    char a[600], b[600];
    const char *ext[3] = {"c3d", "csv", "json"};
    int i;
    (void)state;
    gen_files("det_a", 7U);
    gen_files("det_b", 7U);
    gen_files("det_c", 8U);
    for (i = 0; i < 3; i++) {
        snprintf(a, sizeof a, "%s/det_a.%s", td_tmpdir(), ext[i]);
        snprintf(b, sizeof b, "%s/det_b.%s", td_tmpdir(), ext[i]);
        assert_true(files_equal(a, b));
    }
    snprintf(a, sizeof a, "%s/det_a.c3d", td_tmpdir());
    snprintf(b, sizeof b, "%s/det_c.c3d", td_tmpdir());
    assert_false(files_equal(a, b));
}

/* Each recorded marker lies within wobble + shift + 5 sigma noise (+ half
 * the merge distance when merged) of its attachment point at t = 0 offsets,
 * and within wobble + noise of the shifted attachment point. */
static void check_truth(const char *model, const char *motion)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    long f;
    int k;
    long checked = 0;
    synth_params_default(&p, model);
    snprintf(p.motion, sizeof p.motion, "%s", motion);
    p.seconds = 4.0;
    p.seed = 11U;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    for (f = 0; f < r.n_frames; f += 7) {
        for (k = 0; k < r.n_markers; k++) {
            const float *o = rec_at_c(&r.rec, f, k);
            sk_vec3_t a0, a1, z;
            double noise = 5.0 * sqrt(3.0) * p.noise_mm * 1e-3;
            double merge = 0.5 * p.merge_mm * 1e-3;
            double wb = r.markers[k].wobble_max_m;
            if (!isfinite(o[0])) {
                continue;
            }
            z = sk_vec3(o[0], o[1], o[2]);
            a0 = synth_attachment(&r, k, f, 0);
            a1 = synth_attachment(&r, k, f, 1);
            assert_true((double)sk_vec3_dist(z, a1) <= wb + noise + merge + 1e-4);
            assert_true((double)sk_vec3_dist(z, a0) <= wb + noise + merge + r.markers[k].shift_max_m + 1e-4);
            checked++;
        }
    }
    assert_true(checked > 100);
    synth_result_free(&r);
}

static void test_truth_consistency(void **state)
{
    (void)state;
    check_truth("sheep", "mixed");
    check_truth("human", "walk");
}

static void check_rates(const char *model, double occ, double ghosts, double seconds)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    long f;
    int k;
    long miss = 0, gh = 0;
    synth_params_default(&p, model);
    p.seconds = seconds;
    p.occlusion = occ;
    p.ghosts = ghosts;
    p.merge_mm = 0.0; /* merged samples would count as missing */
    p.seed = 5U;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    for (f = 0; f < r.n_frames; f++) {
        for (k = 0; k < r.rec.n_points; k++) {
            int present = rec_present(&r.rec, f, k);
            if (k < r.n_markers) {
                miss += !present;
            } else {
                gh += present;
            }
        }
    }
    {
        double got_occ = (double)miss / ((double)r.n_frames * r.n_markers);
        double got_gh = (double)gh / (double)r.n_frames;
        print_message("%s: occlusion asked %.3f got %.3f; ghosts asked %.2f got %.2f\n", model, occ, got_occ,
                      ghosts, got_gh);
        assert_true(fabs(got_occ - occ) <= 0.2 * occ);
        assert_true(fabs(got_gh - ghosts) <= 0.05 * ghosts); /* closed-loop births */
        assert_true(fabs(r.stats.occluded_fraction - got_occ) < 1e-9);
    }
    synth_result_free(&r);
}

static void test_artifact_rates(void **state)
{
    (void)state;
    check_rates("sheep", 0.05, 0.5, 30.0);
    check_rates("sheep", 0.15, 2.0, 20.0);
    check_rates("human", 0.05, 0.5, 40.0);
}

static void check_limits(const char *model, const char *motion)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    long f;
    uint32_t s;
    const float tol = 2e-3f;
    synth_params_default(&p, model);
    snprintf(p.motion, sizeof p.motion, "%s", motion);
    p.seconds = 8.0;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    for (f = 0; f < r.n_frames; f++) {
        for (s = 1; s < r.model.n_segments; s++) {
            sk_vec3_t rv = sk_quat_to_rotvec(r.poses[f].q[s]);
            const sk_segment_t *sg = &r.model.seg[s];
            assert_true(rv.x >= sg->lim_lo_rad.x - tol && rv.x <= sg->lim_hi_rad.x + tol);
            assert_true(rv.y >= sg->lim_lo_rad.y - tol && rv.y <= sg->lim_hi_rad.y + tol);
            assert_true(rv.z >= sg->lim_lo_rad.z - tol && rv.z <= sg->lim_hi_rad.z + tol);
        }
    }
    synth_result_free(&r);
}

static void test_joint_limits(void **state)
{
    (void)state;
    check_limits("sheep", "mixed");
    check_limits("sheep", "graze");
    check_limits("human", "mixed");
}


/* Continuity of the truth motion: no joint of a real body moves faster than
 * it can. Bounds (per frame: bound x dt):
 *  - human: 10 m/s for every joint (the hand and foot are the fastest
 *    points; ~4-5 m/s in walking swing, up to ~8-10 m/s in fast arm swings);
 *  - sheep: 6 m/s for every joint (hoof swing at a trot ~2-3 x body speed of
 *    1.4 m/s; a head shake stays below it);
 *  - pelvis: 3 m/s (above a brisk walk / trot of the reference subjects) and
 *    an acceleration of 30 m/s^2 (3 g; walking pelvis accelerations are
 *    ~2-5 m/s^2, sit-to-stand less).
 * Markers (present in consecutive frames, merging off) may move the joint
 * bound x 1.2 (a marker sits up to a segment radius off the bone) plus the
 * wobble change (0.5 m/s x dt) plus 6 sigma of the noise difference.
 * The human "jump" is held to the same pelvis bounds: take-off at
 * 2.2 m/s (a countermovement jump takes off at ~2-2.5 m/s), flight under
 * g, landing decelerated at ~11 m/s^2 (real landings can exceed 3 g for a
 * few frames; the generator's landing is softer, so 30 m/s^2 holds). */
static void check_continuity(const char *model, const char *motion, uint64_t seed, double seconds)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    sk_vec3_t *prev = NULL, *cur = NULL, *pprev = NULL;
    const int human = strcmp(model, "human") == 0;
    const int builtin = human || strcmp(model, "sheep") == 0;
    /* a model file (the mouse, 3 cm tall): bounds of its size */
    const double vj = human ? 10.0 : builtin ? 6.0 : 1.0;
    const double vp = builtin ? 3.0 : 0.3;
    const double ap = 30.0;
    const int check_pelvis = 1;
    double dt, worst_j = 0.0, worst_p = 0.0, worst_a = 0.0, worst_m = 0.0;
    long f;
    uint32_t j;
    int k;
    int32_t pel;
    synth_params_default(&p, model);
    snprintf(p.motion, sizeof p.motion, "%s", motion);
    p.seconds = seconds;
    p.seed = seed;
    p.cameras = 0;
    p.merge_mm = 0.0;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    dt = 1.0 / r.rate_hz;
    pel = sk_model_find_joint(&r.model, builtin ? "pelvis" : "hip_centre");
    assert_true(pel >= 0);
    prev = calloc(SK_MAX_JOINTS, sizeof *prev);
    cur = calloc(SK_MAX_JOINTS, sizeof *cur);
    pprev = calloc(SK_MAX_JOINTS, sizeof *pprev);
    assert_non_null(prev);
    assert_non_null(cur);
    assert_non_null(pprev);
    for (f = 0; f < r.n_frames; f++) {
        sk_frames_t fr;
        sk_vec3_t *t;
        (void)sk_fk(&r.model, &r.poses[f], &fr);
        (void)sk_fk_joints(&r.model, &fr, cur);
        if (f > 0) {
            for (j = 0; j < r.model.n_joints; j++) {
                double d = (double)sk_vec3_dist(cur[j], prev[j]) / dt;
                if ((int32_t)j == pel) {
                    worst_p = d > worst_p ? d : worst_p;
                } else {
                    worst_j = d > worst_j ? d : worst_j;
                }
            }
        }
        if (f > 1) {
            sk_vec3_t a = sk_vec3_add(sk_vec3_sub(cur[pel], sk_vec3_scale(prev[pel], 2.0f)), pprev[pel]);
            double an = (double)sk_vec3_norm(a) / (dt * dt);
            worst_a = an > worst_a ? an : worst_a;
        }
        if (f > 0) {
            for (k = 0; k < r.n_markers; k++) {
                const float *o = rec_at_c(&r.rec, f, k);
                const float *q = rec_at_c(&r.rec, f - 1, k);
                if (isfinite(o[0]) && isfinite(q[0])) {
                    double dx = (double)(o[0] - q[0]), dy = (double)(o[1] - q[1]), dz = (double)(o[2] - q[2]);
                    double d = sqrt(dx * dx + dy * dy + dz * dz);
                    double lim = (1.2 * vj + 0.5) * dt + 6.0 * sqrt(6.0) * p.noise_mm * 1e-3;
                    worst_m = d / lim > worst_m ? d / lim : worst_m;
                }
            }
        }
        t = pprev;
        pprev = prev;
        prev = cur;
        cur = t;
    }
    print_message("%s %s seed %lu: max joint %.2f m/s (<= %.0f), pelvis %.2f m/s (<= %.0f), pelvis acc %.1f m/s^2 "
                  "(<= %.0f)%s, marker step %.2f of its bound\n",
                  model, motion, (unsigned long)seed, worst_j, vj, worst_p, vp, worst_a, ap,
                  check_pelvis ? "" : " [pelvis not asserted]", worst_m);
    assert_true(worst_j <= vj);
    if (check_pelvis) {
        assert_true(worst_p <= vp);
        assert_true(worst_a <= ap);
    }
    assert_true(worst_m <= 1.0);
    free(prev);
    free(cur);
    free(pprev);
    synth_result_free(&r);
}

static void test_continuity(void **state)
{
    static const uint64_t seeds[2] = {101U, 7U};
    int biped, s;
    (void)state;
    for (biped = 0; biped < 2; biped++) {
        const char *const *mo = synth_motion_names(biped);
        for (; *mo != NULL; mo++) {
            if (strcmp(*mo, "bvh") == 0) {
                continue;
            }
            for (s = 0; s < 2; s++) {
                check_continuity(biped ? "human" : "sheep", *mo, seeds[s], s == 0 ? 20.0 : 10.0);
            }
        }
    }
}

/* A quadruped model file that is not the sheep (the mouse): the generic gait
 * on a treadmill. Every gait spell of "mixed" (24 s: walk, trot, bound,
 * stand) is continuous, including the blends between spells; the lowest
 * bone point is near the floor in every frame; the root stays over the
 * origin; while walking some leg is in the air and standing all four are
 * down; a sheep motion is refused for it. */
static void test_generic_quadruped(void **state)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    long f;
    long lifted_walk = 0, lifted_stand = 0;
    double floor_err = 0.0;
    (void)state;
    check_continuity("models/mouse.model", "mixed", 5U, 24.0);
    check_continuity("models/mouse.model", "bound", 6U, 5.0);
    synth_params_default(&p, "models/mouse.model");
    p.seconds = 24.0;
    p.seed = 5U;
    p.n_markers = 11;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    assert_int_equal(r.n_markers, 11);
    for (f = 0; f < r.n_frames; f++) {
        sk_frames_t fr;
        uint32_t s;
        int k;
        double zmin = 1e9;
        double t = (double)f / r.rate_hz;
        int down = 0;
        assert_int_equal(sk_fk(&r.model, &r.poses[f], &fr), SK_OK);
        for (s = 0; s < r.model.n_segments; s++) {
            sk_vec3_t a, b;
            sk_frames_bone(&r.model, &fr, s, &a, &b);
            zmin = a.z < zmin ? a.z : zmin;
            zmin = b.z < zmin ? b.z : zmin;
        }
        floor_err = fabs(zmin) > floor_err ? fabs(zmin) : floor_err;
        assert_true(fabsf(r.poses[f].root_m.x) < 1e-6f && fabsf(r.poses[f].root_m.y) < 1e-6f);
        for (k = 0; k < 4; k++) down += r.stance[f * 4 + k] != 0;
        if (t > 0.5 && t < 5.5 && down < 4) lifted_walk++;
        if (t > 18.5 && t < 23.5 && down < 4) lifted_stand++;
    }
    /* the root's height is low-passed (20 Hz): the lowest point stays
     * within 1.5 mm of the floor (the animal is 29 mm tall) */
    print_message("mouse mixed seed 5: lowest bone point at most %.2f mm off the floor\n", 1000.0 * floor_err);
    assert_true(floor_err < 0.0015);
    assert_true(lifted_walk > r.n_frames / 10);
    assert_int_equal(lifted_stand, 0);
    synth_result_free(&r);
    snprintf(p.motion, sizeof p.motion, "graze");
    assert_int_equal(synth_run(&p, &r, err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown motion 'graze'"));
}

/* Grazing: the muzzle comes down towards the grass with all four hoofs
 * planted and no joint limit exceeded. The target is the floor (< 6 cm);
 * the generator reaches 8-10 cm so far (docs/synthetic.md, "Not fixed"),
 * so the bound asserted is 12 cm (it was ~0.4 m). */
static void test_graze_reaches_down(void **state)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    double zmin = 1e9;
    long f;
    int32_t hj;
    (void)state;
    synth_params_default(&p, "sheep");
    snprintf(p.motion, sizeof p.motion, "graze");
    p.seconds = 8.0;
    p.seed = 3U;
    p.cameras = 0;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    hj = sk_model_find_joint(&r.model, "head_end");
    assert_true(hj >= 0);
    for (f = 0; f < r.n_frames; f++) {
        sk_frames_t fr;
        sk_vec3_t js[SK_MAX_JOINTS];
        (void)sk_fk(&r.model, &r.poses[f], &fr);
        (void)sk_fk_joints(&r.model, &fr, js);
        zmin = (double)js[hj].z < zmin ? (double)js[hj].z : zmin;
    }
    print_message("sheep graze: lowest muzzle %.3f m, limit excess %.4f rad, foot slide %.1f mm/s\n", zmin,
                  r.stats.joint_limit_excess_rad, r.stats.foot_slide_mm_s);
    assert_true(zmin < 0.12);
    assert_true(zmin > 0.0);
    assert_true(r.stats.foot_slide_mm_s < 5.0);
    synth_result_free(&r);
}

/* Sheep mixed, seeds where the old generator failed: no joint moves more
 * than 5 cm in one frame (15 m/s at 300 Hz; a walk/trot switch in one frame
 * moved a swinging hoof 9-16 cm, 30-50 m/s, and IK branch flips of legs
 * held out of reach 17-38 cm), and the hoofs marked standing stay on the
 * floor (foot_stance_z_mm, their mean height: 16-54 mm on 9002, 660, 679,
 * 686, 696 with the fore feet folded in the air; now < 0.1 mm). The largest
 * steps left (up to 40 mm, docs/synthetic.md) are legs held at the joint
 * speed limit while a stance hoof is out of reach. */
static void test_sheep_mixed_plausible(void **state)
{
    static const uint64_t seeds[6] = {9002U, 660U, 679U, 686U, 696U, 5007U};
    int s;
    (void)state;
    for (s = 0; s < 6; s++) {
        synth_params_t p;
        synth_result_t r;
        char err[256];
        sk_vec3_t a[SK_MAX_JOINTS], b[SK_MAX_JOINTS];
        double worst = 0.0;
        long f, fw = 0;
        uint32_t j;
        synth_params_default(&p, "sheep");
        snprintf(p.motion, sizeof p.motion, "mixed");
        p.seconds = 30.0;
        p.seed = seeds[s];
        p.rate_hz = 300.0;
        p.cameras = 0;
        assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
        for (f = 0; f < r.n_frames; f++) {
            sk_frames_t fr;
            sk_vec3_t *cur = (f % 2 == 0) ? a : b, *prev = (f % 2 == 0) ? b : a;
            (void)sk_fk(&r.model, &r.poses[f], &fr);
            (void)sk_fk_joints(&r.model, &fr, cur);
            for (j = 0; f > 0 && j < r.model.n_joints; j++) {
                double d = (double)sk_vec3_dist(cur[j], prev[j]);
                if (d > worst) {
                    worst = d;
                    fw = f;
                }
            }
        }
        print_message("sheep mixed seed %lu: largest joint step %.1f mm (frame %ld, <= 50), stance hoofs %.3f mm up "
                      "(<= 2)\n",
                      (unsigned long)seeds[s], 1000.0 * worst, fw, r.stats.foot_stance_z_mm);
        assert_true(worst <= 0.050);
        assert_true(r.stats.foot_stance_z_mm <= 2.0);
        synth_result_free(&r);
    }
}

/* Human walk: stance feet stay planted (the generator's own statistic). */
static void test_walk_feet_planted(void **state)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    (void)state;
    synth_params_default(&p, "human");
    snprintf(p.motion, sizeof p.motion, "walk");
    p.seconds = 20.0;
    p.seed = 101U;
    p.cameras = 0;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    print_message("human walk: foot slide %.1f mm/s in stance, worst drift %.1f mm\n", r.stats.foot_slide_mm_s,
                  r.stats.foot_slide_max_mm);
    assert_true(r.stats.foot_slide_mm_s < 10.0);
    synth_result_free(&r);
}

/* BVH retargeting (--motion-bvh): CMU 131_01 ("start, walk, stop", 120 Hz,
 * Y-up) drives the human model. Generated at the capture's rate so that
 * frames coincide; the model's thigh, shank, upper-arm and forearm
 * directions are compared with the capture's bones (converted to Z-up the
 * same way: x forward = file z, y left = file x, z up = file y). Bounds:
 * mean angle <= 10 deg per bone over the file; the continuity bounds of
 * test_continuity (joints 10 m/s, pelvis 3 m/s and 30 m/s^2), except the two
 * toe tips, which may reach 1.1 x the capture's own toe-tip speed (the file
 * has a kick at ~10.4 m/s near frame 725). The capture's
 * jitter (raw pelvis accelerations up to 50 m/s^2) is what the generator's
 * 8 Hz zero-lag low-pass removes; the directions are compared with the raw
 * file, so they include that smoothing. */
static void test_bvh_retarget(void **state)
{
    static const char *const jm[6][2] = {{"l_hip", "l_knee"},      {"l_knee", "l_ankle"},
                                         {"l_shoulder", "l_elbow"}, {"l_elbow", "l_wrist"},
                                         {"r_hip", "r_knee"},      {"r_knee", "r_ankle"}};
    static const char *const jb[6][2] = {{"LeftHip", "LeftKnee"},          {"LeftKnee", "LeftAnkle"},
                                         {"LeftShoulder", "LeftElbow"},    {"LeftElbow", "LeftWrist"},
                                         {"RightHip", "RightKnee"},        {"RightKnee", "RightAnkle"}};
    static const char *const bone_name[6] = {"l thigh", "l shank", "l upper arm", "l forearm", "r thigh",
                                             "r shank"};
    char path[SYNTH_PATH_LEN];
    char err[256];
    synth_params_t p;
    synth_result_t r;
    bvhr_t b;
    double *pos;
    double sum[6] = {0, 0, 0, 0, 0, 0}, worst_mean = 0.0;
    double worst_j = 0.0, worst_p = 0.0, worst_a = 0.0;
    int worst_jn = 0;
    long worst_jf = 0;
    double worst_t = 0.0, toe_cap = 0.0;
    int32_t toe_m[2];
    int im[6][2], ib[6][2];
    int32_t pel;
    long f, n;
    int k, e;
    sk_vec3_t prev[SK_MAX_JOINTS], pprev[SK_MAX_JOINTS], cur[SK_MAX_JOINTS];
    (void)state;
    if (td_path(path, sizeof path, "bvh/131_01.bvh") == NULL) {
        skip();
    }
    assert_int_equal(bvhr_read(path, &b, err, sizeof err), 0);
    synth_params_default(&p, "human");
    snprintf(p.motion_bvh, sizeof p.motion_bvh, "%s", path);
    p.rate_hz = 1.0 / b.frame_time_s;
    p.seconds = (double)b.n_frames * b.frame_time_s;
    p.seed = 3U;
    p.cameras = 0;
    /* a subject of the capture's size (hip-ankle 14.2 file units x 0.0254/0.45
     * = 0.80 m = 0.491 H): retargeting keeps the timing, so a taller subject
     * moves proportionally faster (the capture's kick near frame 726 takes
     * the right toe to 9.6 m/s) */
    p.height_m = 1.63;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    pos = malloc(sizeof(double) * 3U * (size_t)b.n_joints);
    assert_non_null(pos);
    for (k = 0; k < 6; k++) {
        for (e = 0; e < 2; e++) {
            im[k][e] = (int)sk_model_find_joint(&r.model, jm[k][e]);
            ib[k][e] = bvhr_find(&b, jb[k][e]);
            assert_true(im[k][e] >= 0 && ib[k][e] >= 0);
        }
    }
    pel = sk_model_find_joint(&r.model, "pelvis");
    n = r.n_frames < b.n_frames ? r.n_frames : b.n_frames;
    /* the capture's own toe-tip speed, in model units (leg-length ratio) */
    {
        double *pp = malloc(sizeof(double) * 3U * (size_t)b.n_joints);
        int tb[2], hb[3];
        double legb, legm, sc;
        assert_non_null(pp);
        tb[0] = bvhr_find(&b, "LeftToe_End");
        tb[1] = bvhr_find(&b, "RightToe_End");
        hb[0] = bvhr_find(&b, "LeftHip");
        hb[1] = bvhr_find(&b, "LeftKnee");
        hb[2] = bvhr_find(&b, "LeftAnkle");
        assert_true(tb[0] >= 0 && tb[1] >= 0 && hb[0] >= 0 && hb[1] >= 0 && hb[2] >= 0);
        bvhr_positions(&b, 0, pos);
        legb = 0.0;
        for (e = 0; e < 2; e++) {
            double dd = 0.0;
            int c;
            for (c = 0; c < 3; c++) {
                double u = pos[3 * hb[e + 1] + c] - pos[3 * hb[e] + c];
                dd += u * u;
            }
            legb += sqrt(dd);
        }
        legm = (double)(sk_vec3_norm(r.model.seg[sk_model_find_segment(&r.model, "l_thigh")].end_m) +
                        sk_vec3_norm(r.model.seg[sk_model_find_segment(&r.model, "l_shank")].end_m));
        sc = legm / legb;
        for (f = 1; f < b.n_frames; f++) {
            bvhr_positions(&b, f - 1, pp);
            bvhr_positions(&b, f, pos);
            for (e = 0; e < 2; e++) {
                double dd = 0.0;
                int c;
                for (c = 0; c < 3; c++) {
                    double u = pos[3 * tb[e] + c] - pp[3 * tb[e] + c];
                    dd += u * u;
                }
                dd = sqrt(dd) * sc / b.frame_time_s;
                toe_cap = dd > toe_cap ? dd : toe_cap;
            }
        }
        free(pp);
        toe_m[0] = sk_model_find_joint(&r.model, "l_toe");
        toe_m[1] = sk_model_find_joint(&r.model, "r_toe");
    }
    for (f = 0; f < n; f++) {
        sk_frames_t fr;
        const double dt = 1.0 / r.rate_hz;
        (void)sk_fk(&r.model, &r.poses[f], &fr);
        (void)sk_fk_joints(&r.model, &fr, cur);
        bvhr_positions(&b, f, pos);
        for (k = 0; k < 6; k++) {
            const double *a = pos + 3 * ib[k][0], *c = pos + 3 * ib[k][1];
            sk_vec3_t db = sk_vec3((float)(c[2] - a[2]), (float)(c[0] - a[0]), (float)(c[1] - a[1]));
            sk_vec3_t dm = sk_vec3_sub(cur[im[k][1]], cur[im[k][0]]);
            double cs = (double)sk_vec3_dot(db, dm) / ((double)sk_vec3_norm(db) * (double)sk_vec3_norm(dm) + 1e-12);
            sum[k] += acos(cs > 1.0 ? 1.0 : (cs < -1.0 ? -1.0 : cs)) * 180.0 / 3.14159265358979;
        }
        if (f > 0) {
            uint32_t j;
            for (j = 0; j < r.model.n_joints; j++) {
                double d = (double)sk_vec3_dist(cur[j], prev[j]) / dt;
                if ((int32_t)j == pel) {
                    worst_p = d > worst_p ? d : worst_p;
                } else if ((int32_t)j == toe_m[0] || (int32_t)j == toe_m[1]) {
                    worst_t = d > worst_t ? d : worst_t;
                } else if (d > worst_j) {
                    worst_j = d;
                    worst_jn = (int)j;
                    worst_jf = f;
                }
            }
        }
        if (f > 1) {
            sk_vec3_t a = sk_vec3_add(sk_vec3_sub(cur[pel], sk_vec3_scale(prev[pel], 2.0f)), pprev[pel]);
            double an = (double)sk_vec3_norm(a) / (dt * dt);
            worst_a = an > worst_a ? an : worst_a;
        }
        memcpy(pprev, prev, sizeof prev);
        memcpy(prev, cur, sizeof cur);
    }
    for (k = 0; k < 6; k++) {
        sum[k] /= (double)n;
        print_message("bvh retarget: %s mean direction error %.2f deg\n", bone_name[k], sum[k]);
        worst_mean = sum[k] > worst_mean ? sum[k] : worst_mean;
    }
    print_message("bvh retarget: max joint %.2f m/s (%s, frame %ld), pelvis %.2f m/s, pelvis acc %.1f m/s^2, "
                  "limit excess %.3f rad\n",
                  worst_j, r.model.joint[worst_jn].name, worst_jf, worst_p, worst_a, r.stats.joint_limit_excess_rad);
    print_message("bvh retarget: toes %.2f m/s (the capture's toe tips reach %.2f m/s in a kick; bound max(10, 1.1 x))\n",
                  worst_t, toe_cap);
    assert_true(worst_mean <= 10.0);
    assert_true(worst_j <= 10.0);
    assert_true(worst_t <= (toe_cap * 1.1 > 10.0 ? toe_cap * 1.1 : 10.0));
    assert_true(worst_p <= 3.0);
    assert_true(worst_a <= 30.0);
    free(pos);
    bvhr_free(&b);
    synth_result_free(&r);
}

/* index of the marker labeled name, -1 none */
static int find_label(const synth_result_t *r, const char *name)
{
    int k;
    for (k = 0; k < r->n_markers; k++) {
        if (strcmp(r->markers[k].label, name) == 0) return k;
    }
    return -1;
}

/* distance of marker k off its segment's bone line: the local offset minus its part along the bone */
static float off_bone(const synth_result_t *r, int k)
{
    const sk_segment_t *sg = &r->model.seg[r->markers[k].segment];
    sk_vec3_t d;
    sk_vec3_t l = r->markers[k].local_m;
    assert_int_equal(sk_vec3_normalize(sg->end_m, &d), SK_OK);
    return sk_vec3_norm(sk_vec3_sub(l, sk_vec3_scale(d, sk_vec3_dot(l, d))));
}

/* synth_run refuses p with an error naming word */
static void refused(const synth_params_t *p, const char *word)
{
    synth_result_t r;
    char err[256];
    assert_int_equal(synth_run(p, &r, err, sizeof err), -1);
    assert_non_null(strstr(err, word));
    synth_result_free(&r);
}

/* --girth: every marker sits that many times its segment radius off the
 * bone (the same random placement otherwise), and a value out of range is
 * refused. */
static void test_girth(void **state)
{
    synth_params_t p;
    synth_result_t a, b;
    char err[256];
    int k;
    (void)state;
    synth_params_default(&p, "human");
    p.seconds = 0.5;
    p.seed = 31;
    assert_int_equal(synth_run(&p, &a, err, sizeof err), 0);
    p.girth = 1.3;
    assert_int_equal(synth_run(&p, &b, err, sizeof err), 0);
    assert_int_equal(a.n_markers, b.n_markers);
    for (k = 0; k < a.n_markers; k++) {
        const sk_segment_t *sg = &a.model.seg[a.markers[k].segment];
        float ra, rb;
        assert_int_equal(a.markers[k].segment, b.markers[k].segment);
        ra = off_bone(&a, k);
        rb = off_bone(&b, k);
        assert_true(ra > 0.8f * sg->radius_m && ra < 1.2f * sg->radius_m);
        assert_true(fabsf(rb - 1.3f * ra) < 1.0e-4f);
    }
    synth_result_free(&a);
    synth_result_free(&b);
    synth_params_default(&p, "human");
    p.girth = 3.0;
    refused(&p, "girth");
}

/* --wrist-deg: the hands move against the forearms (by about the amplitude,
 * at most a little more with the deviation and twist), the other segments'
 * rotations are those of the rigid-wrist recording; 0 leaves the hands rigid
 * (identity against the forearm in every frame); out of range refused */
static void test_wrist_motion(void **state)
{
    synth_params_t p;
    synth_result_t a, b;
    char err[256];
    const float d2r = 3.14159265f / 180.0f;
    int32_t hand, farm;
    long f;
    float rigid = 0.0f, moving = 0.0f, other = 0.0f;
    (void)state;
    synth_params_default(&p, "human");
    p.seconds = 4.0;
    p.seed = 33;
    snprintf(p.motion, sizeof p.motion, "%s", "stand");
    assert_int_equal(synth_run(&p, &a, err, sizeof err), 0);
    p.wrist_deg = 30.0;
    assert_int_equal(synth_run(&p, &b, err, sizeof err), 0);
    hand = sk_model_find_segment(&a.model, "l_hand");
    farm = sk_model_find_segment(&a.model, "l_forearm");
    assert_true(hand >= 0 && farm >= 0);
    assert_int_equal(a.n_frames, b.n_frames);
    for (f = 0; f < a.n_frames; f++) {
        uint32_t s;
        float ra = sk_vec3_norm(sk_quat_to_rotvec(a.poses[f].q[hand]));
        float rb = sk_vec3_norm(sk_quat_to_rotvec(b.poses[f].q[hand]));
        rigid = (ra > rigid) ? ra : rigid;
        moving = (rb > moving) ? rb : moving;
        for (s = 0; s < a.model.n_segments; s++) {
            if (strstr(a.model.seg[s].name, "hand") == NULL && strstr(a.model.seg[s].name, "forearm") == NULL) {
                sk_quat_t qa = a.poses[f].q[s], qb = b.poses[f].q[s];
                float dq = fabsf(qa.w - qb.w) + fabsf(qa.x - qb.x) + fabsf(qa.y - qb.y) + fabsf(qa.z - qb.z);
                other = (dq > other) ? dq : other;
            }
        }
    }
    print_message("hand against forearm: rigid %.4f rad, moving up to %.3f rad\n", (double)rigid, (double)moving);
    assert_true(rigid < 1.0e-6f);
    assert_true(moving > 25.0f * d2r && moving < 40.0f * d2r);
    assert_true(other < 1.0e-6f);
    synth_result_free(&a);
    synth_result_free(&b);
    synth_params_default(&p, "human");
    p.wrist_deg = 90.0;
    refused(&p, "wrist");
}

/* --pairs-mm: each foot's and hand's second marker sits the asked distance
 * from its first (on the segment, in its rest frame); every other marker is
 * where it was without the option, and an out-of-range value is refused */
static void test_marker_pairs(void **state)
{
    synth_params_t p;
    synth_result_t a, b;
    char err[256];
    int k, pairs = 0, moved = 0;
    (void)state;
    synth_params_default(&p, "human");
    p.seconds = 0.5;
    p.seed = 35;
    assert_int_equal(synth_run(&p, &a, err, sizeof err), 0);
    p.pairs_mm = 30.0;
    assert_int_equal(synth_run(&p, &b, err, sizeof err), 0);
    assert_int_equal(a.n_markers, b.n_markers);
    for (k = 0; k < b.n_markers; k++) {
        const sk_segment_t *sg = &b.model.seg[b.markers[k].segment];
        float d = sk_vec3_dist(a.markers[k].local_m, b.markers[k].local_m);
        assert_int_equal(a.markers[k].segment, b.markers[k].segment);
        if (sg->limb_level == 3U && k > 0 && b.markers[k - 1].segment == b.markers[k].segment &&
            (k < 2 || b.markers[k - 2].segment != b.markers[k].segment)) {
            float sep = sk_vec3_dist(b.markers[k - 1].local_m, b.markers[k].local_m);
            assert_true(fabsf(sep - 0.030f) < 1.0e-4f);
            assert_true(fabsf(off_bone(&b, k - 1) - off_bone(&b, k)) < 1.0e-4f); /* as far off the bone as its first */
            pairs++;
            moved += d > 1.0e-3f;
        } else if (k == 0 || b.markers[k - 1].segment != b.markers[k].segment || sg->limb_level != 3U) {
            /* every first marker of a segment, and every marker off the
             * feet and hands, is where it was */
            assert_true(d < 1.0e-6f);
        }
    }
    print_message("%d foot and hand pairs at 30 mm, %d of them moved\n", pairs, moved);
    assert_int_equal(pairs, 4);
    assert_true(moved >= 3);
    synth_result_free(&a);
    synth_result_free(&b);
    synth_params_default(&p, "human");
    p.pairs_mm = 5.0;
    refused(&p, "pairs");
    synth_params_default(&p, "human");
    p.pairs_mm = 30.0;
    p.landmarks = 1;
    refused(&p, "pairs");
}

/* --landmarks: the 39 markers of a full-body protocol, each at its site;
 * the right side mirrors the left, the distances scale with height and
 * build, and bony sites sit nearer the bone than the segment's radius */
static void test_landmarks(void **state)
{
    synth_params_t p;
    synth_result_t a, b;
    char err[256];
    int k, j, lk, rk;
    (void)state;
    synth_params_default(&p, "human");
    p.seconds = 0.5;
    p.seed = 31;
    p.height_m = 1.75;
    p.landmarks = 1;
    assert_int_equal(synth_run(&p, &a, err, sizeof err), 0);
    assert_int_equal(a.n_markers, 39);
    for (k = 0; k < a.n_markers; k++) {
        for (j = k + 1; j < a.n_markers; j++) assert_string_not_equal(a.markers[k].label, a.markers[j].label);
    }
    lk = find_label(&a, "LKNE");
    rk = find_label(&a, "RKNE");
    assert_true(lk >= 0 && rk >= 0 && find_label(&a, "C7") >= 0 && find_label(&a, "RBAK") >= 0);
    assert_int_equal(a.markers[lk].segment, sk_model_find_segment(&a.model, "l_thigh"));
    assert_int_equal(a.markers[rk].segment, sk_model_find_segment(&a.model, "r_thigh"));
    /* mirrored: left is +y in the rest frame */
    assert_true(a.markers[lk].local_m.y > 0.04f);
    assert_true(fabsf(a.markers[lk].local_m.y + a.markers[rk].local_m.y) < 1.0e-5f);
    assert_true(fabsf(a.markers[lk].local_m.x - a.markers[rk].local_m.x) < 1.0e-5f);
    /* the knee's lateral epicondyle: 5.5 cm off the bone at 1.75 m, inside the thigh's radius */
    assert_true(fabsf(off_bone(&a, lk) - 0.055f) < 1.0e-4f);
    assert_true(off_bone(&a, lk) < a.model.seg[a.markers[lk].segment].radius_m);
    p.height_m = 1.75 * 1.1;
    p.girth = 1.2;
    assert_int_equal(synth_run(&p, &b, err, sizeof err), 0);
    for (k = 0; k < a.n_markers; k++) {
        assert_string_equal(a.markers[k].label, b.markers[k].label);
        assert_true(fabsf(off_bone(&b, k) - 1.1f * 1.2f * off_bone(&a, k)) < 2.0e-4f);
    }
    synth_result_free(&a);
    synth_result_free(&b);
    synth_params_default(&p, "sheep");
    p.landmarks = 1;
    refused(&p, "landmarks");
    synth_params_default(&p, "human");
    p.landmarks = 1;
    p.n_markers = 41;
    refused(&p, "landmarks");
}

static void test_bad_options(void **state)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    (void)state;
    synth_params_default(&p, "sheep");
    p.occlusion = -0.1;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), -1);
    assert_non_null(strstr(err, "occlusion"));
    assert_null(strchr(err, '\n'));
    synth_params_default(&p, "sheep");
    p.ghosts = -1.0;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), -1);
    synth_params_default(&p, "sheep");
    p.n_markers = 0;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), -1);
    synth_params_default(&p, "sheep");
    snprintf(p.motion, sizeof p.motion, "moonwalk");
    assert_int_equal(synth_run(&p, &r, err, sizeof err), -1);
    assert_non_null(strstr(err, "motion"));
    synth_params_default(&p, "giraffe");
    assert_int_equal(synth_run(&p, &r, err, sizeof err), -1);
    assert_non_null(strstr(err, "model"));
    synth_params_default(&p, "sheep");
    p.seconds = 0.0;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), -1);
    synth_result_free(&r);
}

static void test_cli(void **state)
{
    char cmd[1400];
    const char *build = getenv("BUILD");
    FILE *f;
    char line[512] = "";
    int rc;
    (void)state;
    if (build == NULL || build[0] == '\0') {
        build = "build";
    }
    snprintf(cmd, sizeof cmd, "%s/skeltrack synth --model sheep --seconds 1 --occlusion -1 --out %s/x.c3d 2>&1",
             build, td_tmpdir());
    f = popen(cmd, "r");
    if (f == NULL) {
        skip();
    }
    if (fgets(line, sizeof line, f) == NULL) {
        line[0] = '\0';
    }
    rc = pclose(f);
    if (strstr(line, "not found") != NULL) {
        skip();
    }
    assert_int_not_equal(rc, 0);
    assert_non_null(strstr(line, "skeltrack: synth:"));
    /* a good run: frames, truth rows */
    snprintf(cmd, sizeof cmd,
             "%s/skeltrack synth --model sheep --seconds 2 --seed 3 --out %s/cli.c3d --truth %s/cli.csv 2>/dev/null"
             " && wc -l < %s/cli.csv",
             build, td_tmpdir(), td_tmpdir(), td_tmpdir());
    f = popen(cmd, "r");
    assert_non_null(f);
    assert_non_null(fgets(line, sizeof line, f));
    assert_int_equal(pclose(f), 0);
    assert_int_equal(atoi(line), 601);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_seed_identical), cmocka_unit_test(test_truth_consistency),
        cmocka_unit_test(test_artifact_rates),      cmocka_unit_test(test_joint_limits),
        cmocka_unit_test(test_girth),
        cmocka_unit_test(test_wrist_motion),
        cmocka_unit_test(test_marker_pairs),
        cmocka_unit_test(test_landmarks),
        cmocka_unit_test(test_bad_options),         cmocka_unit_test(test_cli),
        cmocka_unit_test(test_continuity),
        cmocka_unit_test(test_generic_quadruped),
        cmocka_unit_test(test_graze_reaches_down),          cmocka_unit_test(test_sheep_mixed_plausible),          cmocka_unit_test(test_walk_feet_planted),
        cmocka_unit_test(test_bvh_retarget),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
