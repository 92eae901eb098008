/* STM32F411CEU6 ("Black Pill"): 512 KiB flash in sectors 0-3 (16 KiB),
   4 (64 KiB), 5-7 (128 KiB); 128 KiB SRAM. The program uses sectors 0-5
   (256 KiB); sectors 6 and 7 (0x08040000, 0x08060000) hold the two slots of
   the configuration store and are never linked into. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
