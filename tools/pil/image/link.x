/* PIL image memory map (docs/pil.md): an STM32F4-class part, 1 MiB flash
   at 0x08000000, 128 KiB SRAM at 0x20000000, a 16 KiB painted stack. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1M
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
ENTRY(fsmc_pil_step)
EXTERN(fsmc_pil_reset)
EXTERN(FSMC_PIL_IO)
SECTIONS
{
  .text : { *(.text .text.*) } > FLASH
  .rodata : ALIGN(4) { *(.rodata .rodata.*) } > FLASH
  .data : ALIGN(8) { *(.data .data.*) } > RAM AT > FLASH
  .bss (NOLOAD) : ALIGN(8) { *(.bss .bss.* COMMON) } > RAM
  .stack (NOLOAD) : ALIGN(8)
  {
    _stack_bottom = .;
    . += 16K;
    _stack_top = .;
  } > RAM
  /DISCARD/ : { *(.ARM.exidx .ARM.exidx.* .ARM.extab.*) }
}
