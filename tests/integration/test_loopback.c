/*
 * test_loopback.c - replay -> serve -> receiver over UDP on the loopback.
 *
 * A synthetic sheep (5 s at 300 Hz, 1500 frames) is sent by `skeltrack
 * replay` at the recording's rate to `skeltrack serve`, which publishes one
 * result packet per frame to this test's socket. Every frame's result must
 * arrive (no loss). A second run at 4x with a burst of malformed packets
 * half-way must give byte-identical results and only a different
 * "malformed" counter. The binary is $BUILD/skeltrack (default build).
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "host/host_port.h"
#include "sk_wire.h"

#define N_FRAMES 1500
static char bin[512];
static char dir[256];
static uint8_t *res_a[N_FRAMES];
static size_t len_a[N_FRAMES];

static int setup(void **state)
{
    const char *b = getenv("BUILD");
    char cmd[1200];
    (void)state;
    snprintf(bin, sizeof bin, "%s/skeltrack", (b != NULL && b[0] != 0) ? b : "build");
    snprintf(dir, sizeof dir, "/tmp/sk_loopback_XXXXXX");
    if (!mkdtemp(dir)) return -1;
    snprintf(cmd, sizeof cmd, "%s synth --model sheep --seconds 5 --rate 300 --seed 3 --out %s/sheep.c3d >/dev/null 2>&1",
             bin, dir);
    return system(cmd) == 0 ? 0 : -1;
}

static int teardown(void **state)
{
    char cmd[600];
    int i;
    (void)state;
    for (i = 0; i < N_FRAMES; i++) free(res_a[i]);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static pid_t spawn_sh(const char *cmd)
{
    pid_t p = fork();
    if (p == 0) {
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    return p;
}

static uint16_t free_port(void)
{
    uint16_t port = 0;
    int fd = host_udp_bind(0, &port);
    if (fd >= 0) close(fd);
    return port;
}

static long counter(const char *path, const char *key)
{
    char line[256];
    long v = -1;
    size_t kl = strlen(key);
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, key, kl) == 0 && line[kl] == ':') v = strtol(line + kl + 1, NULL, 10);
    }
    fclose(f);
    return v;
}

/* One replay -> serve run; results by frame number into res/len. Returns
 * the number of distinct frames received. */
static int run_once(const char *replay_opts, uint8_t **res, size_t *len, const char *stats)
{
    static uint8_t buf[SK_WIRE_MAX_BYTES + 16];
    static sk_wire_result_t r;
    char cmd[1500];
    uint16_t p_in = free_port(), p_out = 0;
    int rx = host_udp_bind(0, &p_out);
    pid_t srv, rep;
    int got = 0, status = 0, done = 0;
    uint64_t t_end;
    assert_true(rx >= 0);
    assert_true(p_in != 0);
    snprintf(cmd, sizeof cmd, "exec %s serve --listen 127.0.0.1:%u --publish 127.0.0.1:%u --model sheep --idle-exit-s 5 --quiet >%s 2>&1",
             bin, (unsigned)p_in, (unsigned)p_out, stats);
    srv = spawn_sh(cmd);
    {
        struct timespec ts = {0, 300000000L};
        nanosleep(&ts, NULL);
    }
    snprintf(cmd, sizeof cmd, "exec %s replay %s/sheep.c3d --to 127.0.0.1:%u --quiet %s >/dev/null", bin, dir, (unsigned)p_in,
             replay_opts);
    rep = spawn_sh(cmd);
    t_end = host_now_us() + 60000000u; /* bound: 60 s */
    while (!done && host_now_us() < t_end) {
        if (host_wait_readable(rx, 50)) {
            ssize_t n;
            while ((n = recv(rx, buf, sizeof buf, 0)) > 0) {
                if (sk_wire_decode_result(buf, (size_t)n, &r) == SK_OK && r.frame_no < N_FRAMES && !res[r.frame_no]) {
                    res[r.frame_no] = malloc((size_t)n);
                    memcpy(res[r.frame_no], buf, (size_t)n);
                    len[r.frame_no] = (size_t)n;
                    got++;
                }
            }
        } else if (waitpid(srv, &status, WNOHANG) == srv) {
            done = 1;
        }
    }
    if (!done) {
        kill(srv, SIGTERM);
        waitpid(srv, &status, 0);
    }
    waitpid(rep, NULL, 0);
    close(rx);
    assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    return got;
}

static void test_every_frame_arrives(void **state)
{
    char stats[300];
    (void)state;
    snprintf(stats, sizeof stats, "%s/serve1.txt", dir);
    assert_int_equal(run_once("--rate-x 1", res_a, len_a, stats), N_FRAMES);
    assert_int_equal(counter(stats, "frames"), N_FRAMES);
    assert_int_equal(counter(stats, "published"), N_FRAMES);
    assert_int_equal(counter(stats, "dropped"), 0);
    assert_int_equal(counter(stats, "malformed"), 0);
}

static void test_malformed_burst_changes_only_a_counter(void **state)
{
    static uint8_t *res_b[N_FRAMES];
    static size_t len_b[N_FRAMES];
    char stats[300];
    int i, same = 0;
    (void)state;
    snprintf(stats, sizeof stats, "%s/serve2.txt", dir);
    assert_int_equal(run_once("--rate-x 4 --malformed 70", res_b, len_b, stats), N_FRAMES);
    assert_int_equal(counter(stats, "frames"), N_FRAMES);
    assert_int_equal(counter(stats, "malformed"), 70);
    assert_int_equal(counter(stats, "dropped"), 0);
    for (i = 0; i < N_FRAMES; i++) {
        if (res_a[i] && res_b[i] && len_a[i] == len_b[i] && memcmp(res_a[i], res_b[i], len_a[i]) == 0) same++;
        free(res_b[i]);
    }
    assert_int_equal(same, N_FRAMES);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_frame_arrives),
        cmocka_unit_test(test_malformed_burst_changes_only_a_counter),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
