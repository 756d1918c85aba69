/*
 * sk_status.h - the one status type of skeltrack.
 *
 * Every public function of the core returns an sk_status_t. SK_OK is zero and
 * every error is negative, so `if (st != SK_OK)` and `if (st < 0)` both work.
 * Bad data is reported with a status and never aborts; SK_ASSERT (sk_config.h)
 * is only for programmer errors.
 */
#ifndef SKELTRACK_SK_STATUS_H
#define SKELTRACK_SK_STATUS_H

typedef enum {
    SK_OK = 0,
    SK_E_ARG = -1,             /* a NULL pointer or an argument out of range */
    SK_E_DIM = -2,             /* sizes that do not fit together */
    SK_E_CAPACITY = -3,        /* more than a compile-time capacity allows */
    SK_E_NONFINITE = -4,       /* NaN or Inf where a finite number is needed */
    SK_E_SINGULAR = -5,        /* a matrix is not positive definite */
    SK_E_NOCONV = -6,          /* an iterative routine hit its cap */
    SK_E_LOST = -7,            /* tracking is lost; re-initialization runs */
    SK_E_AGAIN = -8,           /* nothing ready yet (non-blocking sources) */
    SK_E_FORMAT = -9,          /* malformed data (files, packets, model text) */
    SK_E_NOT_INITIALIZED = -10,/* the tracker has not been initialized yet */
    SK_E_CANNOT_INIT = -11,    /* an initialization method declined this frame */
    SK_E_TIME = -12            /* a frame whose time does not advance */
} sk_status_t;

/* A short, constant, English name of a status ("SK_E_ARG"...). Never NULL. */
const char *sk_status_str(sk_status_t st);

#endif /* SKELTRACK_SK_STATUS_H */
