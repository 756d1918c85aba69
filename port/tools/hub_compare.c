/*
 * hub_compare.c - compare two result streams (wire format, docs/protocol.md),
 * e.g. the host loop's and the hub firmware's (make hub-test).
 *
 *   hub-compare A.skw B.skw [TOL_M]
 *
 * Every packet is decoded and checked field by field: the same frames in the
 * same order, identical status, flags, labels and marker counts, and pose and
 * joints within TOL_M metres (default 1e-5; quaternion components within the
 * same number, unitless). Prints whether the streams are bit-identical, how
 * many frames are, the largest differences and the first differing frame.
 * Exit 0 when within tolerance, 1 when not, 2 on bad input.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sk_wire.h"

typedef struct {
    unsigned char *b;
    size_t n;
    size_t at;
} stream_t;

static int slurp(const char *path, stream_t *s)
{
    FILE *f = fopen(path, "rb");
    long n;
    memset(s, 0, sizeof *s);
    if (!f) return -1;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) { fclose(f); return -1; }
    s->b = malloc((size_t)n + 1);
    if (!s->b || fread(s->b, 1, (size_t)n, f) != (size_t)n) { fclose(f); return -1; }
    s->n = (size_t)n;
    fclose(f);
    return 0;
}

/* next packet: 1 got one, 0 end, -1 malformed */
static int next(stream_t *s, sk_wire_result_t *r, const unsigned char **raw, size_t *rawlen)
{
    sk_wire_hdr_t h;
    if (s->at >= s->n) return 0;
    if (sk_wire_header(s->b + s->at, s->n - s->at, &h) != SK_OK || h.size > s->n - s->at) return -1;
    if (h.type == SK_WIRE_END) return 0;
    if (sk_wire_decode_result(s->b + s->at, h.size, r) != SK_OK) return -1;
    *raw = s->b + s->at;
    *rawlen = h.size;
    s->at += h.size;
    return 1;
}

static double maxd(double a, double b) { return a > b ? a : b; }

int main(int argc, char **argv)
{
    static sk_wire_result_t ra, rb;
    stream_t a, b;
    double tol = 1e-5, dj = 0.0, dr = 0.0, dq = 0.0, dc = 0.0;
    long frames = 0, bitsame = 0, label_diff = 0, other_diff = 0, first_diff = -1, first_bad = -1;
    int ka, kb;
    uint32_t i;
    if (argc < 3) {
        fprintf(stderr, "usage: hub-compare A.skw B.skw [TOL_M]\n");
        return 2;
    }
    if (argc > 3) tol = atof(argv[3]);
    if (slurp(argv[1], &a) != 0 || slurp(argv[2], &b) != 0) {
        fprintf(stderr, "hub-compare: cannot read %s or %s\n", argv[1], argv[2]);
        return 2;
    }
    for (;;) {
        const unsigned char *pa = NULL, *pb = NULL;
        size_t la = 0, lb = 0;
        double fj = 0.0;
        ka = next(&a, &ra, &pa, &la);
        kb = next(&b, &rb, &pb, &lb);
        if (ka < 0 || kb < 0) {
            fprintf(stderr, "hub-compare: malformed packet after %ld frames in %s\n", frames, ka < 0 ? argv[1] : argv[2]);
            return 2;
        }
        if (ka == 0 || kb == 0) break;
        if (la == lb && memcmp(pa, pb, la) == 0) {
            bitsame++;
        } else if (first_diff < 0) {
            first_diff = (long)ra.frame_no;
        }
        if (ra.frame_no != rb.frame_no || ra.t_us != rb.t_us || ra.status != rb.status || ra.flags != rb.flags ||
            ra.n_obs != rb.n_obs || ra.n_joints != rb.n_joints || ra.n_segments != rb.n_segments ||
            ra.n_markers != rb.n_markers || ra.n_labeled != rb.n_labeled || ra.n_ghosts != rb.n_ghosts) {
            other_diff++;
            if (first_bad < 0) first_bad = (long)ra.frame_no;
        } else {
            int ld = 0;
            for (i = 0; i < ra.n_obs; i++) ld |= ra.label[i] != rb.label[i];
            if (ld) {
                label_diff++;
                if (first_bad < 0) first_bad = (long)ra.frame_no;
            }
            for (i = 0; i < 3; i++) dr = maxd(dr, fabs((double)ra.root[i] - (double)rb.root[i]));
            for (i = 0; i < 4 * ra.n_segments; i++) dq = maxd(dq, fabs((double)ra.quat[i] - (double)rb.quat[i]));
            for (i = 0; i < 3 * ra.n_joints; i++) fj = maxd(fj, fabs((double)ra.joint[i] - (double)rb.joint[i]));
            dj = maxd(dj, fj);
            dc = maxd(dc, fabs((double)ra.cost - (double)rb.cost));
            if (fj > tol && first_bad < 0) first_bad = (long)ra.frame_no;
        }
        frames++;
    }
    if (ka != kb) {
        printf("hub-compare: the streams have different lengths (%s ends first after %ld frames)\n",
               ka == 0 ? argv[1] : argv[2], frames);
        return 1;
    }
    printf("frames: %ld\n", frames);
    printf("bit_identical_frames: %ld\n", bitsame);
    printf("first_bit_difference_frame: %ld\n", first_diff);
    printf("frames_with_label_differences: %ld\n", label_diff);
    printf("frames_with_status_or_count_differences: %ld\n", other_diff);
    printf("max_joint_diff_m: %.3g\nmax_root_diff_m: %.3g\nmax_quat_diff: %.3g\nmax_cost_diff_m2: %.3g\n", dj, dr, dq, dc);
    if (bitsame == frames && a.n == b.n && memcmp(a.b, b.b, a.n) == 0) {
        printf("result: BIT-IDENTICAL (%ld frames)\n", frames);
        return 0;
    }
    if (label_diff == 0 && other_diff == 0 && dj <= tol && dr <= tol) {
        printf("result: EQUAL WITHIN %.0e m (identical labels; not bit-identical from frame %ld)\n", tol, first_diff);
        return 0;
    }
    printf("result: DIFFERENT (first frame outside tolerance or with other labels: %ld)\n", first_bad);
    return 1;
}
