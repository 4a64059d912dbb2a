/* Linker script of the dosekit bare-metal test image: QEMU's MPS2-AN500 (Cortex-M7, FPv5-D16).
 * Regions are sized like the flight part this image stands for (Microchip SAMV71Q21RT /
 * SAMRH71: 2 MiB flash, 384 KiB SRAM), placed where MPS2-AN500 has memory: ZBT SSRAM1 at 0x0
 * (QEMU loads the image there and reads the vector table at VTOR = 0) and SSRAM2/3 at
 * 0x20000000. No heap: there is no .heap section and no `end`/`_end` symbol, so newlib's _sbrk
 * cannot link (the image is also linked with --wrap on every allocator, see CMakeLists.txt). */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 2048K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 384K
}

/* Main stack (MSP), at the top of RAM, no section of its own (so `size` reports the real
 * .data/.bss); the vector-image runner paints it to measure its high-water mark. */
__stack_size = 32K;
__stack_top = ORIGIN(RAM) + LENGTH(RAM);
__stack_limit = __stack_top - __stack_size;

SECTIONS
{
  .vectors : ALIGN(128)
  {
    KEEP(*(.vectors))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
  } > FLASH

  .rodata : ALIGN(8)
  {
    *(.rodata .rodata.*)
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .preinit_array : ALIGN(4)
  {
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
  } > FLASH
  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  /* Initialised data: stored in flash (LMA), copied to RAM by Reset_Handler. */
  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  ASSERT(__bss_end <= __stack_limit, "dosekit image: .data + .bss overlap the stack")

  /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) }
}
