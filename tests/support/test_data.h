/*
 * test_data.h - where tests find the shared real recordings, and how they
 * skip when those are absent.
 *
 * The folder is $SKELTRACK_DATA (set by `make test`), else ../shared/data
 * relative to the project root. Tests never copy the files anywhere.
 */
#ifndef SKELTRACK_TEST_DATA_H
#define SKELTRACK_TEST_DATA_H

#include <stddef.h>

/* The data folder, or NULL when it does not exist. */
const char *td_data_dir(void);

/*
 * Full path of a file under the data folder into buf. Returns buf, or NULL
 * when the folder or the file is absent (the caller then calls skip()).
 */
const char *td_path(char *buf, size_t len, const char *rel);

/* A fresh scratch directory for this test binary under $BUILD/tmp (created). */
const char *td_tmpdir(void);

#endif
