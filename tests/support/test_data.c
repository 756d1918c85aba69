/*
 * test_data.c - locating the shared recordings and a scratch folder for tests.
 */
#include "test_data.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

static int is_dir(const char *p)
{
    struct stat st;
    return p != NULL && stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

const char *td_data_dir(void)
{
    const char *env = getenv("SKELTRACK_DATA");
    if (env != NULL && env[0] != '\0') {
        return is_dir(env) ? env : NULL;
    }
    return is_dir("../shared/data") ? "../shared/data" : NULL;
}

const char *td_path(char *buf, size_t len, const char *rel)
{
    const char *dir = td_data_dir();
    struct stat st;
    if (dir == NULL || buf == NULL || rel == NULL) {
        return NULL;
    }
    if ((size_t)snprintf(buf, len, "%s/%s", dir, rel) >= len) {
        return NULL;
    }
    if (stat(buf, &st) != 0 || !S_ISREG(st.st_mode)) {
        return NULL;
    }
    return buf;
}

const char *td_tmpdir(void)
{
    static char dir[512];
    const char *build = getenv("BUILD");
    if (dir[0] != '\0') {
        return dir;
    }
    if (build == NULL || build[0] == '\0') {
        build = "build";
    }
    snprintf(dir, sizeof dir, "%s/tmp/t%ld", build, (long)getpid());
    {
        char cmd[600];
        snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
        if (system(cmd) != 0) {
            snprintf(dir, sizeof dir, "/tmp");
        }
    }
    return dir;
}

int td_cli_bin(char *buf, size_t len, const char *who)
{
    const char *b = getenv("BUILD");
    struct stat st;
    snprintf(buf, len, "%s/skeltrack", (b != NULL && b[0] != 0) ? b : "build");
    if (stat(buf, &st) != 0) {
        fprintf(stderr, "%s: %s does not exist; run `make` (or `make test`) first\n", who, buf);
        return -1;
    }
    return 0;
}

void td_read_all(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n = 0;
    buf[0] = 0;
    if (f == NULL) {
        return;
    }
    n = fread(buf, 1, cap - 1, f);
    buf[n] = 0;
    fclose(f);
}

int td_run_cmd(const char *dir, const char *cmd, unsigned timeout_s, char *out, size_t out_cap, char *err,
               size_t err_cap)
{
    size_t n = strlen(cmd) + 2 * strlen(dir) + 64;
    char *line = malloc(n);
    char o[1024], e[1024], t[32] = "";
    int rc;
    if (line == NULL) {
        return -1;
    }
    snprintf(o, sizeof o, "%s/out.txt", dir);
    snprintf(e, sizeof e, "%s/err.txt", dir);
    if (timeout_s > 0) {
        snprintf(t, sizeof t, "timeout %u ", timeout_s);
    }
    snprintf(line, n, "%s%s </dev/null >'%s' 2>'%s'", t, cmd, o, e);
    rc = system(line);
    free(line);
    td_read_all(o, out, out_cap);
    td_read_all(e, err, err_cap);
    if (rc == -1 || !WIFEXITED(rc)) {
        return -1;
    }
    return WEXITSTATUS(rc);
}

int td_count_lines(const char *s)
{
    int n = 0;
    for (; *s != 0; s++) {
        n += *s == '\n';
    }
    return n;
}

double td_field(const char *buf, const char *key)
{
    char pat[80];
    const char *p;
    snprintf(pat, sizeof pat, "\n%s: ", key);
    if (strncmp(buf, pat + 1, strlen(pat + 1)) == 0) {
        p = buf + strlen(pat + 1);
    } else {
        p = strstr(buf, pat);
        if (p == NULL) {
            print_error("no '%s:' line in:\n%s\n", key, buf);
            fail();
        }
        p += strlen(pat);
    }
    return strtod(p, NULL);
}
