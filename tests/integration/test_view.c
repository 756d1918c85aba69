/*
 * test_view.c - `skeltrack view` from the outside: the page is one
 * self-contained HTML file (no network, no external script), bounded in
 * size (decimation), and - when Debian's headless Chromium is installed -
 * it really draws: a screenshot of the page must show the skeleton (dark
 * lines) and coloured markers in the middle of the canvas, on the canvas
 * background elsewhere. Without chromium that test is skipped (CMocka
 * skip, with a line saying why); .ci/run installs it when it can.
 *
 * The screenshot is a PNG; it is decoded here by a small inflate (RFC 1951)
 * and PNG unfilter of our own, so the test needs nothing beyond libc and
 * CMocka. The binary is $BUILD/skeltrack (BUILD defaults to "build").
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "test_data.h"

#define OUT_MAX (1 << 20)

static char bin[512];
static char out_buf[OUT_MAX];
static char err_buf[OUT_MAX];
#define PATH_LEN 700

static char dir[512];
static char path_h[PATH_LEN], path_hl[PATH_LEN], path_hj[PATH_LEN], path_html[PATH_LEN];

static int run_cmd(const char *cmd_line)
{
    return td_run_cmd(dir, cmd_line, 0U, out_buf, sizeof out_buf, err_buf, sizeof err_buf);
}

static int run(const char *args)
{
    char cmd[8192 + 512];
    snprintf(cmd, sizeof cmd, "%s %s", bin, args);
    return run_cmd(cmd);
}

static int setup(void **state)
{
    char args[4096];
    (void)state;
    if (td_cli_bin(bin, sizeof bin, "test_view") != 0) {
        return -1;
    }
    /* absolute: chromium gets a file:// URL */
    {
        const char *t = td_tmpdir();
        char cwd[256];
        if (t[0] == '/') {
            snprintf(dir, sizeof dir, "%s", t);
        } else if (getcwd(cwd, sizeof cwd) != NULL) {
            snprintf(dir, sizeof dir, "%s/%s", cwd, t);
        } else {
            fprintf(stderr, "test_view: no working directory\n");
            return -1;
        }
    }
    snprintf(path_h, sizeof path_h, "%s/h.c3d", dir);
    snprintf(path_hl, sizeof path_hl, "%s/h.labeled.c3d", dir);
    snprintf(path_hj, sizeof path_hj, "%s/h.joints.csv", dir);
    snprintf(path_html, sizeof path_html, "%s/view.html", dir);
    snprintf(args, sizeof args, "synth --model human --motion walk --seconds 3 --seed 78 --out '%s' --truth '%s/h.truth.csv'",
             path_h, dir);
    if (run(args) != 0) {
        fprintf(stderr, "test_view: synth failed: %s\n", err_buf);
        return -1;
    }
    snprintf(args, sizeof args, "track --model human --init tpose --in '%s' --out '%s' --joints '%s' --quiet", path_h, path_hl,
             path_hj);
    if (run(args) != 0) {
        fprintf(stderr, "test_view: track failed: %s\n", err_buf);
        return -1;
    }
    return 0;
}

static char page[1 << 23];

static void test_page(void **state)
{
    char args[4096];
    (void)state;
    snprintf(args, sizeof args, "view '%s' '%s' '%s' -o '%s'", path_h, path_hl, path_hj, path_html);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out_buf, "\nframes: 300\n"));
    assert_non_null(strstr(out_buf, "\nframes_in_page: 300\n"));
    assert_non_null(strstr(out_buf, "\nevery: 1\n"));
    assert_non_null(strstr(out_buf, "\njoints: 22\n"));
    td_read_all(path_html, page, sizeof page);
    assert_true(strncmp(page, "<!DOCTYPE html>", 15) == 0);
    assert_non_null(strstr(page, "<canvas id=\"cv\""));
    assert_non_null(strstr(page, "id=\"play\""));
    assert_non_null(strstr(page, "type=\"range\""));
    assert_non_null(strstr(page, "\"model\": \"human\""));
    assert_non_null(strstr(page, "\"frames_total\": 300"));
    assert_non_null(strstr(page, "\"labels\": [\"M00_"));
    assert_non_null(strstr(page, "</html>"));
    /* self-contained: no external script, style, image or address */
    assert_null(strstr(page, "<script src"));
    assert_null(strstr(page, "<link"));
    assert_null(strstr(page, "http://"));
    assert_null(strstr(page, "https://"));
    assert_null(strstr(page, "url("));
    assert_null(strstr(page, "import "));
    /* deterministic */
    {
        static char page2[1 << 23];
        char p2[PATH_LEN];
        snprintf(p2, sizeof p2, "%s/view2.html", dir);
        snprintf(args, sizeof args, "view '%s' '%s' '%s' -o '%s'", path_h, path_hl, path_hj, p2);
        assert_int_equal(run(args), 0);
        td_read_all(p2, page2, sizeof page2);
        assert_string_equal(page, page2);
    }
}

static void test_decimation(void **state)
{
    char args[4096], p2[PATH_LEN];
    (void)state;
    snprintf(p2, sizeof p2, "%s/small.html", dir);
    snprintf(args, sizeof args, "view '%s' '%s' '%s' -o '%s' --max-frames 40", path_h, path_hl, path_hj, p2);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out_buf, "\nframes_in_page: 38\n")); /* every 8th of 300 */
    assert_non_null(strstr(out_buf, "\nevery: 8\n"));
    assert_non_null(strstr(out_buf, "decimated: every 8-th frame"));
    td_read_all(p2, page, sizeof page);
    assert_non_null(strstr(page, "38 of 300 frames shown (every 8-th frame"));
    assert_non_null(strstr(page, "\"every\": 8"));
}

static void test_errors(void **state)
{
    char args[4096], bad[PATH_LEN];
    (void)state;
    snprintf(bad, sizeof bad, "%s/no_such.c3d", dir);
    snprintf(args, sizeof args, "view '%s' '%s' '%s' -o '%s/e.html'", path_h, bad, path_hj, dir);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    {
        char pre[PATH_LEN + 32];
        snprintf(pre, sizeof pre, "skeltrack: %s: ", bad);
        assert_true(strncmp(err_buf, pre, strlen(pre)) == 0);
    }
    /* the joints of another model */
    snprintf(args, sizeof args, "view '%s' '%s' '%s' -o '%s/e.html' --model sheep", path_h, path_hl, path_hj, dir);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_true(strncmp(err_buf, "skeltrack: sheep: ", 18) == 0);
    /* unwritable output */
    snprintf(args, sizeof args, "view '%s' '%s' '%s' -o '%s/no_dir/e.html'", path_h, path_hl, path_hj, dir);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_non_null(strstr(err_buf, "no_dir/e.html: "));
    /* usage */
    assert_int_equal(run("view a b"), 2);
    assert_int_equal(td_count_lines(err_buf), 1);
}

/* ---- PNG reading: inflate (RFC 1951) + PNG unfilter ------------------------ */

typedef struct {
    const unsigned char *in;
    size_t in_len, in_pos;
    unsigned bit_buf, bit_cnt;
    unsigned char *out;
    size_t out_len, out_pos;
    int err;
} inflate_t;

static unsigned get_bits(inflate_t *s, unsigned n)
{
    unsigned v = s->bit_buf;
    while (s->bit_cnt < n) {
        if (s->in_pos >= s->in_len) {
            s->err = 1;
            return 0;
        }
        v |= (unsigned)s->in[s->in_pos++] << s->bit_cnt;
        s->bit_cnt += 8;
    }
    s->bit_buf = v >> n;
    s->bit_cnt -= n;
    return v & ((1U << n) - 1U);
}

typedef struct {
    short count[16];  /* codes of each length */
    short symbol[320]; /* symbols ordered by code */
} huff_t;

static int huff_build(huff_t *h, const short *len, int n)
{
    short offs[16];
    int i, left = 1;
    memset(h->count, 0, sizeof h->count);
    for (i = 0; i < n; i++) h->count[len[i]]++;
    if (h->count[0] == n) return 0;
    for (i = 1; i < 16; i++) {
        left <<= 1;
        left -= h->count[i];
        if (left < 0) return -1;
    }
    offs[1] = 0;
    for (i = 1; i < 15; i++) offs[i + 1] = (short)(offs[i] + h->count[i]);
    for (i = 0; i < n; i++) {
        if (len[i] != 0) h->symbol[offs[len[i]]++] = (short)i;
    }
    return 0;
}

static int huff_decode(inflate_t *s, const huff_t *h)
{
    int code = 0, first = 0, index = 0, len;
    for (len = 1; len < 16; len++) {
        int count;
        code |= (int)get_bits(s, 1);
        count = h->count[len];
        if (code - count < first) return h->symbol[index + (code - first)];
        index += count;
        first += count;
        first <<= 1;
        code <<= 1;
        if (s->err) return -1;
    }
    s->err = 1;
    return -1;
}

static const short len_base[29] = {3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
static const short len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
static const short dist_base[30] = {1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537, 2049, 3073,
                                    4097, 6145, 8193, 12289, 16385, 24577};
static const short dist_extra[30] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

static int inflate_codes(inflate_t *s, const huff_t *lc, const huff_t *dc)
{
    for (;;) {
        int sym = huff_decode(s, lc);
        if (s->err || sym < 0) return -1;
        if (sym < 256) {
            if (s->out_pos >= s->out_len) return -1;
            s->out[s->out_pos++] = (unsigned char)sym;
        } else if (sym == 256) {
            return 0;
        } else {
            int len, dist;
            sym -= 257;
            if (sym >= 29) return -1;
            len = len_base[sym] + (int)get_bits(s, (unsigned)len_extra[sym]);
            sym = huff_decode(s, dc);
            if (sym < 0 || sym >= 30) return -1;
            dist = dist_base[sym] + (int)get_bits(s, (unsigned)dist_extra[sym]);
            if (s->err || (size_t)dist > s->out_pos || s->out_pos + (size_t)len > s->out_len) return -1;
            while (len-- > 0) {
                s->out[s->out_pos] = s->out[s->out_pos - (size_t)dist];
                s->out_pos++;
            }
        }
    }
}

static int inflate_all(inflate_t *s)
{
    int last;
    do {
        unsigned type;
        last = (int)get_bits(s, 1);
        type = get_bits(s, 2);
        if (s->err) return -1;
        if (type == 0) {
            unsigned len, nlen;
            s->bit_buf = 0;
            s->bit_cnt = 0;
            if (s->in_pos + 4 > s->in_len) return -1;
            len = s->in[s->in_pos] | ((unsigned)s->in[s->in_pos + 1] << 8);
            nlen = s->in[s->in_pos + 2] | ((unsigned)s->in[s->in_pos + 3] << 8);
            s->in_pos += 4;
            if (len != (~nlen & 0xffffU) || s->in_pos + len > s->in_len || s->out_pos + len > s->out_len) return -1;
            memcpy(s->out + s->out_pos, s->in + s->in_pos, len);
            s->in_pos += len;
            s->out_pos += len;
        } else if (type == 1 || type == 2) {
            static huff_t lc, dc;
            short lens[320];
            int i;
            if (type == 1) {
                for (i = 0; i < 144; i++) lens[i] = 8;
                for (; i < 256; i++) lens[i] = 9;
                for (; i < 280; i++) lens[i] = 7;
                for (; i < 288; i++) lens[i] = 8;
                huff_build(&lc, lens, 288);
                for (i = 0; i < 30; i++) lens[i] = 5;
                huff_build(&dc, lens, 30);
            } else {
                static const short order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
                huff_t cc;
                int nlen = (int)get_bits(s, 5) + 257, ndist = (int)get_bits(s, 5) + 1, ncode = (int)get_bits(s, 4) + 4;
                if (nlen > 286 || ndist > 30) return -1;
                for (i = 0; i < 19; i++) lens[order[i]] = i < ncode ? (short)get_bits(s, 3) : 0;
                if (huff_build(&cc, lens, 19) != 0) return -1;
                for (i = 0; i < nlen + ndist;) {
                    int sym = huff_decode(s, &cc), rep = 0;
                    short val = 0;
                    if (sym < 0 || s->err) return -1;
                    if (sym < 16) {
                        lens[i++] = (short)sym;
                        continue;
                    }
                    if (sym == 16) {
                        if (i == 0) return -1;
                        val = lens[i - 1];
                        rep = 3 + (int)get_bits(s, 2);
                    } else if (sym == 17) {
                        rep = 3 + (int)get_bits(s, 3);
                    } else {
                        rep = 11 + (int)get_bits(s, 7);
                    }
                    if (i + rep > nlen + ndist) return -1;
                    while (rep-- > 0) lens[i++] = val;
                }
                if (huff_build(&lc, lens, nlen) != 0 || huff_build(&dc, lens + nlen, ndist) != 0) return -1;
            }
            if (inflate_codes(s, &lc, &dc) != 0) return -1;
        } else {
            return -1;
        }
    } while (!last);
    return 0;
}

typedef struct {
    int w, h;
    unsigned char *rgb; /* w*h*3 */
} image_t;

static unsigned be32(const unsigned char *p)
{
    return ((unsigned)p[0] << 24) | ((unsigned)p[1] << 16) | ((unsigned)p[2] << 8) | p[3];
}

static int paeth(int a, int b, int c)
{
    int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

/* 8-bit RGB or RGBA, non-interlaced PNG to RGB. 0 / -1 with a reason. */
static int png_read(const char *path, image_t *img, char *why, size_t wl)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf = NULL, *idat = NULL, *raw = NULL;
    long n;
    size_t pos = 8, idat_len = 0, raw_len, x;
    int ctype = -1, bpp, y, rc = -1;
    inflate_t s;
    memset(img, 0, sizeof *img);
    if (f == NULL) {
        snprintf(why, wl, "cannot open %s", path);
        return -1;
    }
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    idat = malloc((size_t)n + 1);
    if (!buf || !idat || fread(buf, 1, (size_t)n, f) != (size_t)n || n < 33 || memcmp(buf, "\x89PNG\r\n\x1a\n", 8) != 0) {
        snprintf(why, wl, "not a PNG");
        goto out;
    }
    while (pos + 12 <= (size_t)n) {
        unsigned len = be32(buf + pos);
        const unsigned char *type = buf + pos + 4, *data = buf + pos + 8;
        if (pos + 12 + len > (size_t)n) break;
        if (!memcmp(type, "IHDR", 4)) {
            img->w = (int)be32(data);
            img->h = (int)be32(data + 4);
            ctype = data[9];
            if (data[8] != 8 || (ctype != 2 && ctype != 6) || data[12] != 0) {
                snprintf(why, wl, "unsupported PNG (depth %d, colour type %d, interlace %d)", data[8], ctype, data[12]);
                goto out;
            }
        } else if (!memcmp(type, "IDAT", 4)) {
            memcpy(idat + idat_len, data, len);
            idat_len += len;
        } else if (!memcmp(type, "IEND", 4)) {
            break;
        }
        pos += 12 + len;
    }
    if (ctype < 0 || img->w <= 0 || img->h <= 0 || img->w > 8000 || img->h > 8000 || idat_len < 2) {
        snprintf(why, wl, "no IHDR or IDAT");
        goto out;
    }
    bpp = ctype == 6 ? 4 : 3;
    raw_len = (size_t)img->h * ((size_t)img->w * (size_t)bpp + 1);
    raw = malloc(raw_len);
    img->rgb = malloc((size_t)img->w * (size_t)img->h * 3);
    if (!raw || !img->rgb) {
        snprintf(why, wl, "out of memory");
        goto out;
    }
    memset(&s, 0, sizeof s);
    s.in = idat + 2; /* zlib header */
    s.in_len = idat_len - 2;
    s.out = raw;
    s.out_len = raw_len;
    if (inflate_all(&s) != 0 || s.out_pos != raw_len) {
        snprintf(why, wl, "bad deflate data (%zu of %zu bytes)", s.out_pos, raw_len);
        goto out;
    }
    for (y = 0; y < img->h; y++) {
        size_t stride = (size_t)img->w * (size_t)bpp;
        unsigned char *row = raw + (size_t)y * (stride + 1), *cur = row + 1;
        const unsigned char *prev = y > 0 ? raw + (size_t)(y - 1) * (stride + 1) + 1 : NULL;
        int ft = row[0];
        for (x = 0; x < stride; x++) {
            int a = x >= (size_t)bpp ? cur[x - (size_t)bpp] : 0, b = prev ? prev[x] : 0;
            int c = (prev && x >= (size_t)bpp) ? prev[x - (size_t)bpp] : 0, v = cur[x];
            switch (ft) {
            case 0: break;
            case 1: v += a; break;
            case 2: v += b; break;
            case 3: v += (a + b) / 2; break;
            case 4: v += paeth(a, b, c); break;
            default:
                snprintf(why, wl, "bad filter type %d", ft);
                goto out;
            }
            cur[x] = (unsigned char)v;
        }
        for (x = 0; x < (size_t)img->w; x++) memcpy(&img->rgb[((size_t)y * (size_t)img->w + x) * 3], &cur[x * (size_t)bpp], 3);
    }
    rc = 0;
out:
    fclose(f);
    free(buf);
    free(idat);
    free(raw);
    if (rc != 0) {
        free(img->rgb);
        img->rgb = NULL;
    }
    return rc;
}

static const char *find_chromium(void)
{
    static const char *const names[] = {"chromium", "chromium-browser", "google-chrome", NULL};
    int i;
    for (i = 0; names[i]; i++) {
        char cmd[128];
        snprintf(cmd, sizeof cmd, "command -v %s >/dev/null 2>&1", names[i]);
        if (system(cmd) == 0) return names[i];
    }
    return NULL;
}

static void test_screenshot(void **state)
{
    const char *chrome = find_chromium();
    char cmd[8192], png[PATH_LEN], why[PATH_LEN + 64], args[4096];
    image_t img;
    long dark = 0, colour = 0, bg_centre = 0, bg_edge = 0, edge_n = 0;
    int x, y, canvas_top = -1;
    (void)state;
    if (chrome == NULL) {
        fprintf(stderr, "test_view: SKIP screenshot: no chromium on PATH (apt-get install chromium)\n");
        skip();
    }
    snprintf(args, sizeof args, "view '%s' '%s' '%s' -o '%s'", path_h, path_hl, path_hj, path_html);
    assert_int_equal(run(args), 0);
    snprintf(png, sizeof png, "%s/view.png", dir);
    remove(png);
    snprintf(cmd, sizeof cmd,
             "timeout 120 %s --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
             "--user-data-dir='%s/chrome-profile' --window-size=800,600 --virtual-time-budget=3000 "
             "--enable-logging=stderr --v=0 --screenshot='%s' 'file://%s'",
             chrome, dir, png, path_html);
    if (run_cmd(cmd) != 0) {
        print_error("chromium failed:\n%s\n", err_buf);
        fail();
    }
    /* the page's script ran to its end without an error */
    assert_non_null(strstr(err_buf, "skeltrack view: drew frame 0 of 300"));
    assert_null(strstr(err_buf, "Uncaught"));
    if (png_read(png, &img, why, sizeof why) != 0) {
        print_error("%s: %s\n", png, why);
        fail();
    }
    assert_int_equal(img.w, 800);
    assert_int_equal(img.h, 600);
    /* the canvas starts below the control bar: the first row of its background */
    for (y = 0; y < img.h && canvas_top < 0; y++) {
        const unsigned char *p = &img.rgb[((size_t)y * 800 + 5) * 3];
        if (p[0] == 0xf4 && p[1] == 0xf4 && p[2] == 0xf0) {
            int k, same = 1;
            for (k = 0; k < 40; k++) {
                const unsigned char *q = &img.rgb[((size_t)y * 800 + 5 + (size_t)k * 4) * 3];
                same &= q[0] == 0xf4 && q[1] == 0xf4 && q[2] == 0xf0;
            }
            if (same && y > 20) canvas_top = y;
        }
    }
    assert_true(canvas_top > 20 && canvas_top < 200);
    for (y = canvas_top; y < img.h; y++) {
        for (x = 0; x < img.w; x++) {
            const unsigned char *p = &img.rgb[((size_t)y * 800 + (size_t)x) * 3];
            int mx = p[0] > p[1] ? (p[0] > p[2] ? p[0] : p[2]) : (p[1] > p[2] ? p[1] : p[2]);
            int mn = p[0] < p[1] ? (p[0] < p[2] ? p[0] : p[2]) : (p[1] < p[2] ? p[1] : p[2]);
            int centre = x > 250 && x < 550 && y > canvas_top + 40 && y < img.h - 20;
            int is_bg = p[0] == 0xf4 && p[1] == 0xf4 && p[2] == 0xf0;
            if (centre) {
                dark += mx < 70;                 /* skeleton lines and joints (#1e1e1e), marker outlines */
                colour += mx - mn > 90;          /* markers: saturated hues */
                bg_centre += is_bg;
            } else if (x < 100 || x > 700) {
                edge_n++;
                bg_edge += is_bg || (mx - mn < 12 && mn > 190); /* background or the floor grid */
            }
        }
    }
    print_message("canvas from y=%d: centre dark %ld, coloured %ld, background %ld; edges %ld of %ld background/grid\n", canvas_top,
                  dark, colour, bg_centre, bg_edge, edge_n);
    assert_true(dark > 150);
    assert_true(colour > 600);
    assert_true(bg_centre > 1000);            /* the subject does not fill the view */
    assert_true(bg_edge > edge_n * 95 / 100); /* nothing but floor and background at the sides */
    free(img.rgb);
    /* playing: the animation advances and throws nothing */
    snprintf(cmd, sizeof cmd,
             "timeout 120 %s --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
             "--user-data-dir='%s/chrome-profile' --window-size=800,600 --virtual-time-budget=2000 "
             "--enable-logging=stderr --v=0 --screenshot='%s' 'file://%s#play'",
             chrome, dir, png, path_html);
    assert_int_equal(run_cmd(cmd), 0);
    assert_non_null(strstr(err_buf, "skeltrack view: playing"));
    assert_null(strstr(err_buf, "Uncaught"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_page),
        cmocka_unit_test(test_decimation),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_screenshot),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
