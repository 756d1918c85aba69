/*
 * fuzz_c3d.c - libFuzzer harness for the C3D reader (sim/c3d.c).
 *
 * Built and run by `make fuzz` (tools/fuzz.sh: clang -fsanitize=fuzzer,address,
 * undefined, linked with the sim and core sources); seeds: the synthetic
 * C3Ds of tests/fuzz/seed_gen.c and ../shared/data's C3Ds cut to 64 KiB.
 * By hand: build/fuzz/bin/fuzz_c3d -max_len=65536 build/fuzz/corpus_fuzz_c3d
 * The reader must return 0 or -1 on any input, never crash or read out of
 * bounds; on 0 the recording must be freeable and its samples readable.
 */
#include <stddef.h>
#include <stdint.h>

#include "rec.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rec_t r;
    char err[256];
    if (rec_read_c3d_mem(data, size, &r, err, sizeof err) == 0) {
        long f;
        int p;
        volatile int present = 0;
        for (f = 0; f < r.n_frames; f++) {
            for (p = 0; p < r.n_points; p++) {
                present += rec_present(&r, f, p);
            }
        }
        (void)present;
    }
    rec_free(&r);
    return 0;
}
