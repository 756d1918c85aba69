/*
 * errfmt.h - the one-line error messages of the host tools.
 */
#ifndef SKELTRACK_SIM_ERRFMT_H
#define SKELTRACK_SIM_ERRFMT_H

#include <stddef.h>
#include <stdio.h>

/* printf into err (errlen bytes, may be NULL/0: then nothing). */
void sim_err(char *err, size_t errlen, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* A reader's reason without a leading "PATH: " (the caller prints the path
 * itself); dflt when err is empty. */
const char *sim_reason(const char *path, const char *err, const char *dflt);

/* "PATH: reason" into err, the reason without a leading "PATH: ". */
void sim_err_path(char *err, size_t errlen, const char *path, const char *reason);

/* Close a file written to path: 0, or -1 with "write error on PATH" in err
 * when any write or the close failed. The file is closed either way. */
int sim_close_written(FILE *f, const char *path, char *err, size_t errlen);

/* Whole-string number parsing: 0 on success, -1 when s is not a number in
 * [lo, hi]. */
int sim_parse_long(const char *s, long lo, long hi, long *out);
int sim_parse_u64(const char *s, unsigned long long *out);

#endif
