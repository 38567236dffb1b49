/* SPDX-License-Identifier: MIT */
/*
 * Linker script of the Cortex-M4F test and benchmark images for QEMU's
 * mps2-an386 machine (ARM MPS2 with the AN386 FPGA image: a Cortex-M4 with
 * the FPv4-SP FPU).  Memory as QEMU models the board: 4 MiB of SSRAM1 at
 * 0x00000000 (code, read-only data and the vector table, which the core reads
 * at reset with VTOR = 0) and 4 MiB of SSRAM2/3 at 0x20000000 (data, bss,
 * stack).  On a real part FLASH and RAM would be the MCU's flash and SRAM.
 */
ENTRY(wl_reset_handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* Stack: the top 64 KiB of RAM, growing down from __stack_top. */
__stack_size = 0x10000;

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    . = ALIGN(4);
    __data_load = .;
    .data : AT (__data_load)
    {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM

    .bss (NOLOAD) :
    {
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    /* newlib's sbrk (unused by the images, but libc may reference it) starts here. */
    end = .;
    __end__ = .;

    __stack_top = ORIGIN(RAM) + LENGTH(RAM);
    __stack_limit = __stack_top - __stack_size;
    ASSERT(__bss_end <= __stack_limit, "RAM overflow: data and bss run into the stack")
}
