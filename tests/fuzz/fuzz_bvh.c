/*
 * fuzz_bvh.c - libFuzzer harness for the BVH reader (bvhr_parse, sim/bvh_read.c),
 * which drives the synthetic generator from real captures (--motion-bvh).
 * Built and run by `make fuzz` (tools/fuzz.sh); seeds: ../shared/data/bvh/
 * cut to its hierarchy and first frames.
 * Contract: -1 with a one-line reason (the caller does not free), or 0 with a
 * hierarchy whose parents come first, channels that fit the frame, and world
 * positions computable for any frame (f is clamped); then bvhr_free.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bvh_read.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static bvhr_t b; /* large: keep it off the stack */
    static double pos[BVHR_MAX_JOINTS * 3];
    static double rot[BVHR_MAX_JOINTS * 9];
    char err[256];
    int j;
    err[0] = '\0';
    if (bvhr_parse((const char *)data, size, &b, err, sizeof err) != 0) {
        if (err[0] == '\0' || strchr(err, '\n') != NULL) {
            abort();
        }
        return 0;
    }
    if (b.n_joints < 1 || b.n_joints > BVHR_MAX_JOINTS || b.n_frames < 0 || b.n_channels < 0) {
        abort();
    }
    for (j = 0; j < b.n_joints; j++) {
        const bvhr_joint_t *q = &b.joint[j];
        if (q->parent >= j || (j > 0 && q->parent < 0) || q->n_channels < 0 || q->n_channels > 6 ||
            q->first_channel < 0 || q->first_channel + q->n_channels > b.n_channels) {
            abort();
        }
    }
    if (b.n_frames > 0 && b.motion == NULL) {
        abort();
    }
    bvhr_pose(&b, 0, pos, rot);
    bvhr_pose(&b, b.n_frames - 1, pos, NULL);
    bvhr_positions(&b, -5, pos);
    bvhr_positions(&b, b.n_frames + 5, pos);
    bvhr_free(&b);
    return 0;
}
