/* Startup for the STM32F405 (Cortex-M4F): vector table, reset handler, stack painting.
   The reset handler enables the FPU (CPACR CP10/CP11 full access) before any C code runs (the
   hard-float ABI may use FPU registers anywhere), copies .data, zeroes .bss, paints the stack
   with a pattern for the high-water measurement, runs the static constructors and main(), and
   leaves through fw_exit() (semihosting SYS_EXIT_EXTENDED: QEMU's exit code). Faults exit with
   code 90+. Semihosting is called directly (bkpt 0xAB) rather than through newlib's rdimon: its
   initialise_monitor_handles() initialises stdio (__sinit), which references malloc, and this
   image must link without any allocator (docs/decisions.md 88). */
#include <stddef.h>
#include <stdint.h>

#include "firmware.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sstack, _estack;
extern void __libc_init_array(void);
extern int main(void);

void Reset_Handler(void);
void reset_c(void);

#define TW_STACK_PAINT 0xC0DEFACEu

/* newlib-nano's __libc_init_array calls _init/_fini (crti is not linked: -nostartfiles). */
void _init(void) {}
void _fini(void) {}

__attribute__((naked)) void Reset_Handler(void) {
  __asm volatile(
      "ldr r0, =0xE000ED88\n" /* CPACR */
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b reset_c\n");
}

void reset_c(void) {
  uint32_t* src = &_sidata;
  for (uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  /* Paint the stack from its bottom up to 64 bytes below the current stack pointer. */
  uint32_t sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* p = &_sstack; (uint32_t)p < sp - 64u; ++p) *p = TW_STACK_PAINT;
  __libc_init_array();
  fw_exit(main());
}

uint32_t fw_stack_high_water(void) {
  const uint32_t* p = &_sstack;
  while (p < &_estack && *p == TW_STACK_PAINT) ++p;
  return (uint32_t)((uintptr_t)&_estack - (uintptr_t)p);
}

uint32_t fw_stack_size(void) { return (uint32_t)((uintptr_t)&_estack - (uintptr_t)&_sstack); }

/* ARM semihosting call: operation in r0, parameter in r1, result in r0. */
static uint32_t semihost(uint32_t op, const void* arg) {
  register uint32_t r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void fw_write(const char* text, uint32_t length) {
  /* SYS_WRITE0 (0x04) writes a NUL-terminated string to the debug console (QEMU: stdout). */
  char chunk[129];
  while (length > 0u) {
    const uint32_t n = length < 128u ? length : 128u;
    for (uint32_t i = 0; i < n; ++i) chunk[i] = text[i];
    chunk[n] = '\0';
    semihost(0x04u, chunk);
    text += n;
    length -= n;
  }
}

void fw_exit(int code) {
  /* SYS_EXIT_EXTENDED (0x20): {ADP_Stopped_ApplicationExit, exit code}. */
  const uint32_t block[2] = {0x20026u, (uint32_t)code};
  semihost(0x20u, block);
  for (;;) {
  }
}

static void fault_exit(int code) { fw_exit(code); }
void NMI_Handler(void) { fault_exit(90); }
void HardFault_Handler(void) { fault_exit(91); }
void MemManage_Handler(void) { fault_exit(92); }
void BusFault_Handler(void) { fault_exit(93); }
void UsageFault_Handler(void) { fault_exit(94); }
void Default_Handler(void) { fault_exit(95); }

typedef void (*vector_t)(void);
/* 16 core exceptions + 82 STM32F405 interrupts, all but reset and faults on Default_Handler. */
__attribute__((section(".isr_vector"), used)) const vector_t g_vectors[16 + 82] = {
    (vector_t)(uintptr_t)&_estack, Reset_Handler, NMI_Handler, HardFault_Handler, MemManage_Handler,
    BusFault_Handler, UsageFault_Handler, 0, 0, 0, 0, Default_Handler /* SVC */, Default_Handler /* DebugMon */, 0,
    Default_Handler /* PendSV */, Default_Handler /* SysTick */,
    [16 ... 16 + 81] = Default_Handler};
