/*
 * fuzz_modelfile.c - libFuzzer harness for the model text parser.
 * Built and run by `make fuzz` (tools/fuzz.sh).
 * Seed corpus: the files in models/ and the built-in models written with
 * modelfile_write (tests/fuzz/seed_gen.c).
 * Contract: -1 with "line N: ..." on one line, or 0 with a model that validates.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "modelfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static sk_model_t m; /* large: keep it off the stack */
    char err[256];
    err[0] = '\0';
    if (modelfile_parse((const char *)data, size, &m, err, sizeof err) != 0) {
        if (strncmp(err, "line ", 5) != 0 || strchr(err, '\n') != NULL) {
            abort();
        }
        return 0;
    }
    if (sk_model_validate(&m) != SK_OK) {
        abort();
    }
    return 0;
}
