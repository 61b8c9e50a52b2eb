/* QEMU mps2-an386 (Cortex-M4) and mps2-an500 (Cortex-M7): 4 MiB of code memory (ZBT SSRAM1)
   and 4 MiB of SRAM (SSRAM2 and 3). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
