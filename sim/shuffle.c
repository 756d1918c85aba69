/*
 * shuffle.c - seeded xorshift64* and the Fisher-Yates shuffle of frames.
 */
#include "shuffle.h"

uint64_t sim_rng_next(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *s = x;
    return x * 2685821657736338717ULL;
}

void sim_shuffle(int *v, int n, uint64_t *rng)
{
    int i;
    for (i = n - 1; i > 0; i--) {
        int k = (int)(sim_rng_next(rng) % (uint64_t)(i + 1));
        int tmp = v[i];
        v[i] = v[k];
        v[k] = tmp;
    }
}
