/*
 * semihost.h - ARM semihosting (bkpt 0xAB on M-profile) as qemu implements
 * it with -semihosting: files on the host, console output, exit.
 */
#ifndef SKELTRACK_HUB_SEMIHOST_H
#define SKELTRACK_HUB_SEMIHOST_H

#include <stddef.h>
#include <stdint.h>

#define SH_OPEN_RB 1U   /* SYS_OPEN modes: "rb" */
#define SH_OPEN_WB 5U   /* "wb" */

int32_t sh_open(const char *path, uint32_t mode);
int32_t sh_close(int32_t fd);
/* Bytes written / read (the host reports what was not transferred). */
size_t sh_write(int32_t fd, const void *buf, size_t n);
size_t sh_read(int32_t fd, void *buf, size_t n);
void sh_write0(const char *s);
/* The command line qemu passes (-semihosting-config arg=...), NUL-terminated;
 * 0 on success. */
int32_t sh_cmdline(char *buf, size_t cap);
/* Stop qemu: code 0 exits qemu with status 0, anything else with status 1. */
void sh_exit(int32_t code) __attribute__((noreturn));

#endif
