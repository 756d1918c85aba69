/*
 * json.c - tiny streaming JSON writer (see json.h).
 */
#include "json.h"

#include <math.h>
#include <string.h>

void json_init(json_t *j, FILE *f)
{
    memset(j, 0, sizeof *j);
    j->f = f;
    if (f == NULL) {
        j->err = 1;
    }
}

static void indent(json_t *j)
{
    int i;
    fputc('\n', j->f);
    for (i = 0; i < j->depth; i++) {
        fputs("  ", j->f);
    }
}

static void put_string(json_t *j, const char *s)
{
    const unsigned char *p = (const unsigned char *)(s != NULL ? s : "");
    fputc('"', j->f);
    for (; *p != '\0'; p++) {
        switch (*p) {
        case '"': fputs("\\\"", j->f); break;
        case '\\': fputs("\\\\", j->f); break;
        case '\n': fputs("\\n", j->f); break;
        case '\r': fputs("\\r", j->f); break;
        case '\t': fputs("\\t", j->f); break;
        default:
            if (*p < 0x20U) {
                fprintf(j->f, "\\u%04x", (unsigned)*p);
            } else {
                fputc((int)*p, j->f);
            }
            break;
        }
    }
    fputc('"', j->f);
}

/* Comma, newline, indentation and "key": before a value. */
static int prefix(json_t *j, const char *key)
{
    if (j->err != 0 || j->f == NULL) {
        return -1;
    }
    if (j->depth > 0) {
        if (j->count[j->depth] > 0) {
            fputc(',', j->f);
        }
        j->count[j->depth]++;
        indent(j);
    } else if (j->count[0] > 0) {
        j->err = 1; /* a second top-level value */
        return -1;
    }
    else {
        j->count[0]++;
    }
    if (key != NULL) {
        put_string(j, key);
        fputs(": ", j->f);
    }
    return 0;
}

static void open(json_t *j, const char *key, int c)
{
    if (prefix(j, key) != 0) {
        return;
    }
    if (j->depth + 1 >= JSON_MAX_DEPTH) {
        j->err = 1;
        return;
    }
    fputc(c, j->f);
    j->depth++;
    j->count[j->depth] = 0;
}

static void close_(json_t *j, int c)
{
    if (j->err != 0 || j->depth <= 0) {
        j->err = 1;
        return;
    }
    j->depth--;
    if (j->count[j->depth + 1] > 0) {
        indent(j);
    }
    fputc(c, j->f);
}

void json_obj_begin(json_t *j, const char *key) { open(j, key, '{'); }
void json_obj_end(json_t *j) { close_(j, '}'); }
void json_arr_begin(json_t *j, const char *key) { open(j, key, '['); }
void json_arr_end(json_t *j) { close_(j, ']'); }

void json_num(json_t *j, const char *key, double v)
{
    if (prefix(j, key) == 0) {
        if (isfinite(v)) {
            fprintf(j->f, "%.9g", v);
        } else {
            fputs("null", j->f);
        }
    }
}

void json_int(json_t *j, const char *key, long v)
{
    if (prefix(j, key) == 0) {
        fprintf(j->f, "%ld", v);
    }
}

void json_bool(json_t *j, const char *key, int v)
{
    if (prefix(j, key) == 0) {
        fputs(v != 0 ? "true" : "false", j->f);
    }
}

void json_str(json_t *j, const char *key, const char *s)
{
    if (prefix(j, key) == 0) {
        put_string(j, s);
    }
}

void json_null(json_t *j, const char *key)
{
    if (prefix(j, key) == 0) {
        fputs("null", j->f);
    }
}

int json_finish(json_t *j)
{
    if (j->f == NULL) {
        return -1;
    }
    if (j->depth != 0) {
        j->err = 1;
    }
    fputc('\n', j->f);
    if (ferror(j->f)) {
        j->err = 1;
    }
    return j->err != 0 ? -1 : 0;
}
