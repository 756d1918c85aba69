/*
 * json.h - a tiny streaming JSON writer for reports and sidecars.
 *
 * The writer tracks nesting and commas; the caller opens and closes objects
 * and arrays in order. Numbers are written with %.9g (doubles) and
 * non-finite numbers as null, strings escaped per RFC 8259. Output is
 * indented two spaces a level so diffs of reports stay readable.
 */
#ifndef SKELTRACK_SIM_JSON_H
#define SKELTRACK_SIM_JSON_H

#include <stdio.h>

#define JSON_MAX_DEPTH 32

typedef struct {
    FILE *f;
    int depth;
    int count[JSON_MAX_DEPTH]; /* items written at each level */
    int err;                   /* sticky: 1 after any misuse or write error */
} json_t;

void json_init(json_t *j, FILE *f);
/* key may be NULL inside arrays (and must be non-NULL inside objects). */
void json_obj_begin(json_t *j, const char *key);
void json_obj_end(json_t *j);
void json_arr_begin(json_t *j, const char *key);
void json_arr_end(json_t *j);
void json_num(json_t *j, const char *key, double v);
void json_int(json_t *j, const char *key, long v);
void json_bool(json_t *j, const char *key, int v);
void json_str(json_t *j, const char *key, const char *s);
void json_null(json_t *j, const char *key);
/* Ends the document with a newline; returns 0, or -1 when anything failed. */
int json_finish(json_t *j);

#endif
