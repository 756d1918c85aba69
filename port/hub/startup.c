/*
 * startup.c - reset and exception vectors of the hub firmware (Cortex-M7).
 *
 * Reset_Handler: enable the FPU (CPACR: full access to CP10 and CP11, then
 * DSB/ISB so the next instruction may use it), copy .data from its load
 * address, zero .bss, paint the stack with a pattern (the watermark tells the
 * deepest stack actually used), call hub_main, and leave qemu through
 * semihosting with hub_main's status. Every fault ends the run with a
 * message instead of hanging.
 */
#include <stdint.h>

#include "hub.h"
#include "semihost.h"

extern uint32_t __data_load;
extern uint32_t __data_start;
extern uint32_t __data_end;
extern uint32_t __bss_start;
extern uint32_t __bss_end;
extern uint32_t __stack_bottom;
extern uint32_t __stack_top;

void Reset_Handler(void) __attribute__((noreturn));
void Fault_Handler(void) __attribute__((noreturn));
void Default_Handler(void) __attribute__((noreturn));

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88U)
#define STACK_PAINT 0xA5A5A5A5U

uint32_t hub_stack_used(void)
{
    const uint32_t *p = &__stack_bottom;
    const uint32_t *top = &__stack_top;
    while ((p < top) && (*p == STACK_PAINT)) {
        p++;
    }
    return (uint32_t)((uintptr_t)top - (uintptr_t)p);
}

uint32_t hub_stack_size(void)
{
    return (uint32_t)((uintptr_t)&__stack_top - (uintptr_t)&__stack_bottom);
}

void Reset_Handler(void)
{
    uint32_t *src = &__data_load;
    uint32_t *dst = &__data_start;
    uint32_t *sp_now;
    int rc;
    SCB_CPACR |= (0xFU << 20);
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    while (dst < &__data_end) {
        *dst = *src;
        dst++;
        src++;
    }
    for (dst = &__bss_start; dst < &__bss_end; dst++) {
        *dst = 0U;
    }
    /* paint the stack below the current frame */
    __asm__ volatile("mov %0, sp" : "=r"(sp_now));
    for (dst = &__stack_bottom; dst < (sp_now - 16); dst++) {
        *dst = STACK_PAINT;
    }
    rc = hub_main();
    sh_exit(rc);
}

void Fault_Handler(void)
{
    sh_write0("skeltrack-hub: fault (HardFault/MemManage/BusFault/UsageFault)\n");
    sh_exit(1);
}

void Default_Handler(void)
{
    sh_write0("skeltrack-hub: unexpected interrupt\n");
    sh_exit(1);
}

typedef void (*vector_t)(void);

/* The Cortex-M vector table: initial SP, then the handlers. */
__attribute__((section(".vectors"), used)) static const vector_t vectors[16] = {
    (vector_t)(uintptr_t)&__stack_top,
    Reset_Handler,
    Default_Handler, /* NMI */
    Fault_Handler,   /* HardFault */
    Fault_Handler,   /* MemManage */
    Fault_Handler,   /* BusFault */
    Fault_Handler,   /* UsageFault */
    0, 0, 0, 0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMon */
    0,
    Default_Handler, /* PendSV */
    Default_Handler, /* SysTick */
};
