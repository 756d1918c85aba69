/*
 * main.c - the skeltrack hub firmware: the shared loop (sk_loop.c) on the
 * hub port (hub_port.c), the tracker in .bss, no heap.
 *
 * Command line (semihosting, qemu -semihosting-config arg=...):
 *   skeltrack-hub FRAMES.skw RESULTS.skw [sheep|human]
 * The tracker runs the built-in model with the default parameters and the
 * standing-pose start (SK_INIT_TPOSE), exactly as `skeltrack serve --model M
 * --init tpose` does on the host.
 */
#include <string.h>

#include "hub.h"
#include "semihost.h"
#include "sk_loop.h"
#include "skeltrack/sk_skeleton.h"
#include "skeltrack/sk_tracker.h"

static sk_tracker_t g_tracker;
static sk_loop_t g_loop;
static hub_port_t g_port;
static sk_port_t g_sk_port;
static char g_cmdline[256];

static void out_s(char *b, uint32_t cap, uint32_t *n, const char *s)
{
    uint32_t i;
    for (i = 0U; (s[i] != '\0') && (i < cap); i++) {
        if ((*n + 1U) < cap) {
            b[*n] = s[i];
            (*n)++;
        }
    }
    b[*n] = '\0';
}

static void out_n(char *b, uint32_t cap, uint32_t *n, uint64_t v)
{
    char d[24];
    char one[2];
    uint32_t k = 0U;
    uint64_t x = v;
    do {
        d[k] = (char)('0' + (int)(x % 10U));
        x /= 10U;
        k++;
    } while ((x > 0U) && (k < 24U));
    one[1] = '\0';
    while (k > 0U) {
        k--;
        one[0] = d[k];
        out_s(b, cap, n, one);
    }
}

/* Split the command line in place into at most max words. */
static uint32_t split_words(char *s, char **w, uint32_t max)
{
    uint32_t n = 0U;
    uint32_t i = 0U;
    while ((s[i] != '\0') && (n < max) && (i < (uint32_t)sizeof g_cmdline)) {
        while (s[i] == ' ') {
            s[i] = '\0';
            i++;
        }
        if (s[i] == '\0') {
            break;
        }
        w[n] = &s[i];
        n++;
        while ((s[i] != '\0') && (s[i] != ' ')) {
            i++;
        }
    }
    return n;
}

int hub_main(void)
{
    char *w[4] = {NULL, NULL, NULL, NULL};
    const char *in_path = "frames.skw";
    const char *out_path = "results.skw";
    const char *model_name = "sheep";
    const sk_model_t *model;
    sk_params_t prm;
    sk_loop_cfg_t cfg;
    sk_loop_stop_t why;
    uint64_t t0;
    uint64_t t1;
    char line[160];
    uint32_t n = 0U;
    uint32_t nw = 0U;

    if (sh_cmdline(g_cmdline, sizeof g_cmdline) == 0) {
        nw = split_words(g_cmdline, w, 4U);
    }
    if (nw >= 2U) { in_path = w[1]; }
    if (nw >= 3U) { out_path = w[2]; }
    if (nw >= 4U) { model_name = w[3]; }
    model = sk_model_builtin(model_name);
    if (model == NULL) {
        sh_write0("skeltrack-hub: unknown model\n");
        return 1;
    }
    sk_params_default(&prm);
    prm.init_method = SK_INIT_TPOSE;
    if (sk_tracker_init(&g_tracker, &prm, model) != SK_OK) {
        sh_write0("skeltrack-hub: tracker init failed\n");
        return 1;
    }
    g_port.in_fd = sh_open(in_path, SH_OPEN_RB);
    g_port.out_fd = sh_open(out_path, SH_OPEN_WB);
    if ((g_port.in_fd < 0) || (g_port.out_fd < 0)) {
        sh_write0("skeltrack-hub: cannot open the frames or results file\n");
        return 1;
    }
    hub_port_make(&g_port, &g_sk_port);
    (void)memset(&cfg, 0, sizeof cfg);
    cfg.max_polls = 100000000U;
    (void)sk_loop_init(&g_loop, &g_tracker, &g_sk_port, &cfg);
    t0 = hub_ticks(&g_port);
    why = sk_loop_run(&g_loop);
    t1 = hub_ticks(&g_port);
    (void)sh_close(g_port.in_fd);
    (void)sh_close(g_port.out_fd);
    sk_loop_report(&g_loop);
    out_s(line, sizeof line, &n, "hub: model ");
    out_s(line, sizeof line, &n, model->name);
    out_s(line, sizeof line, &n, " sizeof tracker ");
    out_n(line, sizeof line, &n, (uint64_t)sizeof g_tracker);
    out_s(line, sizeof line, &n, " run ticks ");
    out_n(line, sizeof line, &n, t1 - t0);
    out_s(line, sizeof line, &n, " (25 MHz) stack used ");
    out_n(line, sizeof line, &n, hub_stack_used());
    out_s(line, sizeof line, &n, " of ");
    out_n(line, sizeof line, &n, hub_stack_size());
    g_sk_port.log(g_sk_port.ctx, line);
    return ((why == SK_LOOP_SOURCE_END) && (g_loop.st.sink_errors == 0U)) ? 0 : 1;
}
