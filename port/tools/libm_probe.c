/*
 * libm_probe.c - the float functions the core uses, evaluated on a fixed set
 * of arguments; built for the hub (newlib, under qemu) and for the host
 * (glibc), the two outputs compared by tools/hub_test.sh to say which
 * functions differ between the two C libraries.
 * Output: for each function (sqrtf sinf cosf atan2f acosf expf) N results
 * as raw little-endian floats.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#define PROBE_N 20000U

static float arg(uint32_t i, float lo, float hi)
{
    return lo + ((hi - lo) * ((float)i / (float)PROBE_N));
}

static float probe_one(uint32_t fn, uint32_t i)
{
    float r;
    switch (fn) {
    case 0U: r = sqrtf(arg(i, 0.0f, 4.0f)); break;
    case 1U: r = sinf(arg(i, -7.0f, 7.0f)); break;
    case 2U: r = cosf(arg(i, -7.0f, 7.0f)); break;
    case 3U: r = atan2f(arg(i, -1.0f, 1.0f), arg((i * 7919U) % PROBE_N, -1.0f, 1.0f)); break;
    case 4U: r = acosf(arg(i, -1.0f, 1.0f)); break;
    default: r = expf(arg(i, -20.0f, 5.0f)); break;
    }
    return r;
}

#ifdef PROBE_HOST
#include <stdio.h>
int main(void)
{
    uint32_t fn;
    uint32_t i;
    for (fn = 0U; fn < 6U; fn++) {
        for (i = 0U; i < PROBE_N; i++) {
            float r = probe_one(fn, i);
            (void)fwrite(&r, sizeof r, 1U, stdout);
        }
    }
    return 0;
}
#else
#include "hub.h"
#include "semihost.h"
int hub_main(void)
{
    static float buf[PROBE_N];
    uint32_t fn;
    uint32_t i;
    int32_t fd = sh_open("libm-hub.bin", SH_OPEN_WB);
    if (fd < 0) {
        return 1;
    }
    for (fn = 0U; fn < 6U; fn++) {
        for (i = 0U; i < PROBE_N; i++) {
            buf[i] = probe_one(fn, i);
        }
        (void)sh_write(fd, buf, sizeof buf);
    }
    (void)sh_close(fd);
    return 0;
}
#endif
