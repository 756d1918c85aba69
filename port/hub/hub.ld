/*
 * hub.ld - linker script of the skeltrack hub firmware for the qemu
 * mps2-an500 board (Cortex-M7). qemu's memory map of the board
 * (`info mtree` in the monitor of qemu-system-arm -M mps2-an500 -S):
 *   0x00000000 .. 0x003fffff  ZBT SSRAM1, 4 MiB   (code: our "flash"; the
 *                                                  vector table sits at 0)
 *   0x20000000 .. 0x203fffff  ZBT SSRAM2&3, 4 MiB (data)
 *   0x60000000 .. 0x60ffffff  PSRAM, 16 MiB       (unused)
 * RAM is limited here to 512 KiB, the budget of an STM32H7-class part's
 * AXI SRAM, so an image that would not fit such a board fails to link.
 * The tracker, the loop and the stack are all in RAM (.bss / .stack); there
 * is no heap section at all.
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 512K
}

STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 0x8000;

ENTRY(Reset_Handler)

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
        KEEP(*(.init)) KEEP(*(.fini))
    } > FLASH

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*); __exidx_end = .; } > FLASH

    . = ALIGN(4);
    __data_load = .;
    .data : AT(__data_load)
    {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM

    .bss (NOLOAD) :
    {
        __bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end = .;
    } > RAM

    .stack (NOLOAD) :
    {
        . = ALIGN(8);
        __stack_bottom = .;
        . = . + STACK_SIZE;
        . = ALIGN(8);
        __stack_top = .;
    } > RAM

    /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) }
}
