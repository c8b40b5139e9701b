#ifndef TUBEWALK_FIRMWARE_H
#define TUBEWALK_FIRMWARE_H
/* Board helpers of the emulated flight (firmware/src): stack high-water mark by painting, the
   SysTick cycle counter and raw semihosting output. Host builds get stubs. */
#include <stdint.h>
#ifdef __cplusplus
extern "C" {
#endif
uint32_t fw_stack_high_water(void); /* bytes of stack ever used (painted words overwritten) */
uint32_t fw_stack_size(void);       /* bytes reserved for the stack */
void fw_write(const char* text, uint32_t length); /* semihosting console (host: stdout) */
void fw_exit(int code) __attribute__((noreturn)); /* semihosting exit (host: exit) */
#ifdef __cplusplus
}
#endif
#endif
