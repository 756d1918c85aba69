/*
 * semihost.c - the semihosting calls of the hub firmware.
 */
#include "semihost.h"

#include <string.h>

#define SYS_OPEN 0x01U
#define SYS_CLOSE 0x02U
#define SYS_WRITE0 0x04U
#define SYS_WRITE 0x05U
#define SYS_READ 0x06U
#define SYS_FLEN 0x0CU
#define SYS_GET_CMDLINE 0x15U
#define SYS_EXIT 0x18U
#define ADP_STOPPED_APPLICATION_EXIT 0x20026U
#define ADP_STOPPED_RUNTIME_ERROR 0x20023U

static int32_t sh_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

int32_t sh_open(const char *path, uint32_t mode)
{
    uint32_t a[3];
    a[0] = (uint32_t)(uintptr_t)path;
    a[1] = mode;
    a[2] = (uint32_t)strlen(path);
    return sh_call(SYS_OPEN, a);
}

int32_t sh_close(int32_t fd)
{
    uint32_t a[1];
    a[0] = (uint32_t)fd;
    return sh_call(SYS_CLOSE, a);
}

size_t sh_write(int32_t fd, const void *buf, size_t n)
{
    uint32_t a[3];
    int32_t left;
    a[0] = (uint32_t)fd;
    a[1] = (uint32_t)(uintptr_t)buf;
    a[2] = (uint32_t)n;
    left = sh_call(SYS_WRITE, a);
    if ((left < 0) || ((size_t)left > n)) {
        return 0U;
    }
    return n - (size_t)left;
}

size_t sh_read(int32_t fd, void *buf, size_t n)
{
    uint32_t a[3];
    int32_t left;
    a[0] = (uint32_t)fd;
    a[1] = (uint32_t)(uintptr_t)buf;
    a[2] = (uint32_t)n;
    left = sh_call(SYS_READ, a);
    if ((left < 0) || ((size_t)left > n)) {
        return 0U;
    }
    return n - (size_t)left;
}

void sh_write0(const char *s)
{
    (void)sh_call(SYS_WRITE0, s);
}

int32_t sh_cmdline(char *buf, size_t cap)
{
    uint32_t a[2];
    int32_t r;
    if (cap < 2U) {
        return -1;
    }
    a[0] = (uint32_t)(uintptr_t)buf;
    a[1] = (uint32_t)(cap - 1U);
    r = sh_call(SYS_GET_CMDLINE, a);
    buf[cap - 1U] = '\0';
    if ((r == 0) && (a[1] < cap)) {
        buf[a[1]] = '\0';
    }
    return r;
}

void sh_exit(int32_t code)
{
    uint32_t reason = (code == 0) ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUNTIME_ERROR;
    (void)sh_call(SYS_EXIT, (const void *)(uintptr_t)reason);
    for (;;) {
        /* not reached: qemu has stopped */
    }
}
