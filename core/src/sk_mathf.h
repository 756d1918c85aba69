/*
 * sk_mathf.h - the two float functions whose C library versions differ
 * between the host (glibc) and the hub (newlib, which fuses multiply-adds
 * inside them): the core computes them itself so both builds give
 * bit-identical results (docs/hub.md). Not part of the public API.
 */
#ifndef SKELTRACK_SK_MATHF_H
#define SKELTRACK_SK_MATHF_H

/* atan2(y, x) in (-pi, pi]; NaN in, NaN out; (0, 0) gives 0 or pi. */
float sk_atan2f(float y, float x);
/* acos(x) in [0, pi] for x in [-1, 1]; NaN outside. */
float sk_acosf(float x);

#endif /* SKELTRACK_SK_MATHF_H */
