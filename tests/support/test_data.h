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

/* $BUILD/skeltrack (build/ by default) into buf; 0, or -1 with a message
 * naming the test (who) when the binary does not exist. */
int td_cli_bin(char *buf, size_t len, const char *who);

/* The file at path into buf, NUL-terminated, cut to cap - 1 bytes; empty
 * when it cannot be read. */
void td_read_all(const char *path, char *buf, size_t cap);

/* Run the shell command line cmd with stdin from /dev/null, stdout and
 * stderr captured into out / err (through files in dir), under
 * timeout(1) when timeout_s > 0 (a hang then exits 124). Returns the exit
 * status, or -1 when the command did not exit normally. */
int td_run_cmd(const char *dir, const char *cmd, unsigned timeout_s, char *out, size_t out_cap, char *err,
               size_t err_cap);

/* Lines (newline characters) in s. */
int td_count_lines(const char *s);

/* The value of a "key: value" line of buf as a double; fails the current
 * test (CMocka fail()) when buf has no such line. */
double td_field(const char *buf, const char *key);

#endif
