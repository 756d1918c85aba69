/*
 * test_data.c - locating the shared recordings and a scratch folder for tests.
 */
#include "test_data.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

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
