/* QEMU mps3-an547 (Cortex-M55, SSE-300): the core starts in the secure state, so code and
   data sit at the secure aliases of the tightly coupled memories: ITCM (512 KiB) at
   0x1000_0000 and DTCM (512 KiB) at 0x3000_0000. */
MEMORY
{
  FLASH : ORIGIN = 0x10000000, LENGTH = 512K
  RAM   : ORIGIN = 0x30000000, LENGTH = 512K
}
