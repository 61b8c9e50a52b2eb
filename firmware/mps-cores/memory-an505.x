/* QEMU mps2-an505 (Cortex-M33, SSE-200): the core starts in the secure state, so code and
   data sit at the secure aliases: ZBT SSRAM1 (4 MiB) at 0x1000_0000 and SSRAM2 (2 MiB) at
   0x3800_0000. */
MEMORY
{
  FLASH : ORIGIN = 0x10000000, LENGTH = 4M
  RAM   : ORIGIN = 0x38000000, LENGTH = 2M
}
