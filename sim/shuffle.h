/*
 * shuffle.h - the seeded generator and shuffle the host tools use to present
 * each frame's points in an order that says nothing about their identity.
 */
#ifndef SKELTRACK_SIM_SHUFFLE_H
#define SKELTRACK_SIM_SHUFFLE_H

#include <stdint.h>

/* xorshift64*: next value of the state *s (s must not start at 0). */
uint64_t sim_rng_next(uint64_t *s);

/* Fisher-Yates shuffle of v[0..n-1] driven by *rng. */
void sim_shuffle(int *v, int n, uint64_t *rng);

#endif
