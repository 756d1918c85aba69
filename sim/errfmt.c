/*
 * errfmt.c - one-line error messages of the host tools.
 */
#include "errfmt.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void sim_err(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    if (err == NULL || errlen == 0) {
        return;
    }
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

const char *sim_reason(const char *path, const char *err, const char *dflt)
{
    size_t n = strlen(path);
    if (err == NULL || err[0] == 0) {
        return dflt;
    }
    if (strncmp(err, path, n) == 0 && err[n] == ':' && err[n + 1] == ' ') {
        return err + n + 2;
    }
    return err;
}
