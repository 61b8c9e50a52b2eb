/* STM32F405RG: 1 MiB of flash at 0x0800_0000 and 128 KiB of SRAM at 0x2000_0000 (SRAM1 and
   SRAM2). The 64 KiB of CCM at 0x1000_0000 are left out: QEMU's netduinoplus2 has none. The
   link fails if the firmware does not fit. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
