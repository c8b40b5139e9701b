/* STM32F405RG memory map (CrazyFlie 2.x, QEMU netduinoplus2): 1 MB flash, 128 KB SRAM
   (+ 64 KB CCM at 0x10000000, unused). Code, vector table and the exported design tables live in
   flash; .data/.bss and the stack in SRAM. The stack takes the top TUBEWALK_STACK bytes of SRAM;
   everything else must fit below it (checked at link time). No heap (docs/onboard.md). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  SRAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}
ENTRY(Reset_Handler)
_stack_size = DEFINED(TUBEWALK_STACK) ? TUBEWALK_STACK : 16K;
_estack = ORIGIN(SRAM) + LENGTH(SRAM);
_sstack = _estack - _stack_size;

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text :
  {
    *(.text*)
    KEEP(*(.init)) KEEP(*(.fini))
    *(.rodata*)
    . = ALIGN(4);
  } > FLASH
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH
  .preinit_array : { PROVIDE_HIDDEN(__preinit_array_start = .); KEEP(*(.preinit_array*)) PROVIDE_HIDDEN(__preinit_array_end = .); } > FLASH
  .init_array : { PROVIDE_HIDDEN(__init_array_start = .); KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array*)) PROVIDE_HIDDEN(__init_array_end = .); } > FLASH
  .fini_array : { PROVIDE_HIDDEN(__fini_array_start = .); KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array*)) PROVIDE_HIDDEN(__fini_array_end = .); } > FLASH
  _sidata = LOADADDR(.data);
  .data : { . = ALIGN(4); _sdata = .; *(.data*) . = ALIGN(4); _edata = .; } > SRAM AT > FLASH
  .bss (NOLOAD) : { . = ALIGN(4); _sbss = .; *(.bss*) *(COMMON) . = ALIGN(4); _ebss = .; } > SRAM
  /* newlib's _sbrk (in the semihosting syscalls) names `end`; nothing may call it (malloc is a
     link error, see firmware/CMakeLists.txt), so the heap is empty: it ends where the stack begins. */
  PROVIDE(end = _ebss);
  PROVIDE(__end__ = _ebss);
  ASSERT(_ebss <= _sstack, "firmware: .data + .bss overlap the stack reservation")
}
