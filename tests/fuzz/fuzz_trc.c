/*
 * fuzz_trc.c - libFuzzer harness for the TRC reader (rec_read_trc_mem).
 * Built and run by `make fuzz` (tools/fuzz.sh).
 * Seed corpus: ../shared/data/trc/ and mouse/, cut to their first 60 rows,
 * and the synthetic TRCs of tests/fuzz/seed_gen.c.
 * A successful read must be self-consistent: every sample all-finite or all-NaN.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "rec.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rec_t r;
    char err[256];
    long f;
    int i;
    err[0] = '\0';
    if (rec_read_trc_mem((const char *)data, size, &r, err, sizeof err) != 0) {
        if (err[0] == '\0' || strchr(err, '\n') != NULL || r.xyz != NULL) {
            abort();
        }
        return 0;
    }
    if (r.n_points <= 0 || r.n_frames <= 0 || r.xyz == NULL || !(r.rate_hz > 0.0)) {
        abort();
    }
    for (f = 0; f < r.n_frames; f++) {
        for (i = 0; i < r.n_points; i++) {
            const float *p = rec_at_c(&r, f, i);
            int n = isfinite(p[0]) + isfinite(p[1]) + isfinite(p[2]);
            if (n != 0 && n != 3) {
                abort();
            }
        }
    }
    rec_free(&r);
    return 0;
}
