/* QEMU mps2-an500 (Cortex-M7): 4 MiB code memory at 0x0, 4 MiB SRAM at 0x2000_0000.
   The measured figures (memory-budget.md) say how much of it each configuration needs. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
