/*
 * errfmt.c - one-line error messages of the host tools.
 */
#include "errfmt.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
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

void sim_err_path(char *err, size_t errlen, const char *path, const char *reason)
{
    sim_err(err, errlen, "%s: %s", path, sim_reason(path, reason, "cannot read"));
}

int sim_parse_long(const char *s, long lo, long hi, long *out)
{
    char *end = NULL;
    long v;
    if (s == NULL || s[0] == '\0') {
        return -1;
    }
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) {
        return -1;
    }
    *out = v;
    return 0;
}

int sim_parse_u64(const char *s, unsigned long long *out)
{
    char *end = NULL;
    unsigned long long v;
    if (s == NULL || s[0] == '\0' || s[0] == '-') {
        return -1;
    }
    errno = 0;
    v = strtoull(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0') {
        return -1;
    }
    *out = v;
    return 0;
}

int sim_close_written(FILE *f, const char *path, char *err, size_t errlen)
{
    int bad = ferror(f) != 0;
    if (fclose(f) != 0) {
        bad = 1;
    }
    if (bad) {
        sim_err(err, errlen, "write error on %s", path);
        return -1;
    }
    return 0;
}
