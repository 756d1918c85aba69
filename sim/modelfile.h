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

/* Scale the bones of each role by factor[role] (SK_ROLE_TRUNK..SK_ROLE_OTHER,
 * 7 factors in (0.2, 5)): a segment's bone end, the joints in its frame and its
 * children's bases in its frame; then the root's rest position is moved
 * vertically so that the rest pose's lowest joint or bone end stays at the
 * height it had (feet on the floor). Radii, limits and height_m are kept (the
 * reference height the lengths were given at: the starts fit a subject's
 * size). Returns 0, or -1 with the reason in err and the model unchanged. */
int model_scale_roles(sk_model_t *m, const float factor[SK_ROLE_OTHER + 1], char *err, size_t errlen);

/* Built-in name ("sheep", "human") or a path to a model file. 0 / -1. */
int model_load_any(const char *name_or_path, sk_model_t *out, char *err, size_t errlen);

#endif
