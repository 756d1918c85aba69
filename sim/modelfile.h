/*
 * modelfile.h - the plain-text skeleton model format (docs/model-format.md),
 * so a lab can describe its own animal.
 */
#ifndef SKELTRACK_SIM_MODELFILE_H
#define SKELTRACK_SIM_MODELFILE_H

#include <stddef.h>
#include "skeltrack/sk_skeleton.h"

/* Parse model text (len bytes, need not be NUL-terminated). Returns 0, or -1
 * with "line N: reason" in err. The result passes sk_model_validate. */
int modelfile_parse(const char *text, size_t len, sk_model_t *out, char *err, size_t errlen);
int modelfile_load(const char *path, sk_model_t *out, char *err, size_t errlen);
/* Write a model in the same format (round-trips through modelfile_parse). */
int modelfile_write(const char *path, const sk_model_t *m, char *err, size_t errlen);

/* Built-in name ("sheep", "human") or a path to a model file. 0 / -1. */
int model_load_any(const char *name_or_path, sk_model_t *out, char *err, size_t errlen);

#endif
