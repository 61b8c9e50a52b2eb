/* nRF51822 (BBC micro:bit v1, QEMU's microbit): 256 KiB of flash at 0 and 16 KiB of RAM at
   0x2000_0000. The link fails if the firmware does not fit. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 16K
}
