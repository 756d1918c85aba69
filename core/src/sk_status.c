/*
 * sk_status.c - names of the status codes, for logs and error messages.
 */
#include "skeltrack/sk_status.h"

const char *sk_status_str(sk_status_t st)
{
    const char *s;
    switch (st) {
    case SK_OK: s = "SK_OK"; break;
    case SK_E_ARG: s = "SK_E_ARG"; break;
    case SK_E_DIM: s = "SK_E_DIM"; break;
    case SK_E_CAPACITY: s = "SK_E_CAPACITY"; break;
    case SK_E_NONFINITE: s = "SK_E_NONFINITE"; break;
    case SK_E_SINGULAR: s = "SK_E_SINGULAR"; break;
    case SK_E_NOCONV: s = "SK_E_NOCONV"; break;
    case SK_E_LOST: s = "SK_E_LOST"; break;
    case SK_E_AGAIN: s = "SK_E_AGAIN"; break;
    case SK_E_FORMAT: s = "SK_E_FORMAT"; break;
    case SK_E_NOT_INITIALIZED: s = "SK_E_NOT_INITIALIZED"; break;
    case SK_E_CANNOT_INIT: s = "SK_E_CANNOT_INIT"; break;
    case SK_E_TIME: s = "SK_E_TIME"; break;
    default: s = "SK_E_UNKNOWN"; break;
    }
    return s;
}
