/* Startup of the replay image on QEMU's mps2-an500 (Cortex-M7, FPv5-D16): the vector table
 * at 0x00000000 (SSRAM1), the reset handler (paints the stack, copies .data, zeroes .bss,
 * enables the FPU, runs the constructors and main, exits through semihosting), the
 * semihosting call and the timer calibration loop. Memory: mps2_an500.ld. */
  .syntax unified
  .cpu cortex-m7
  .thumb

  .section .isr_vector, "a", %progbits
  .global lidarwx_vectors
lidarwx_vectors:
  .word __stack_top
  .word Reset_Handler
  .word Fault_Handler /* NMI */
  .word Fault_Handler /* HardFault */
  .word Fault_Handler /* MemManage */
  .word Fault_Handler /* BusFault */
  .word Fault_Handler /* UsageFault */
  .word 0, 0, 0, 0
  .word Fault_Handler /* SVCall */
  .word Fault_Handler /* DebugMonitor */
  .word 0
  .word Fault_Handler /* PendSV */
  .word Fault_Handler /* SysTick */
  .size lidarwx_vectors, . - lidarwx_vectors

  .text
  .thumb_func
  .global Reset_Handler
  .type Reset_Handler, %function
Reset_Handler:
  /* Paint the stack region below the initial SP (nothing is on it yet). */
  ldr r0, =__stack_bottom
  ldr r1, =__stack_top
  ldr r2, =0xA5A5A5A5
1:
  cmp r0, r1
  bhs 2f
  str r2, [r0], #4
  b 1b
2:
  /* .data from its load address in flash. */
  ldr r0, =__data_start
  ldr r1, =__data_end
  ldr r2, =__data_load
3:
  cmp r0, r1
  bhs 4f
  ldr r3, [r2], #4
  str r3, [r0], #4
  b 3b
4:
  /* .bss to zero. */
  ldr r0, =__bss_start
  ldr r1, =__bss_end
  movs r2, #0
5:
  cmp r0, r1
  bhs 6f
  str r2, [r0], #4
  b 5b
6:
  /* CPACR: full access to CP10 and CP11 (the FPU) before any floating-point instruction. */
  ldr r0, =0xE000ED88
  ldr r1, [r0]
  orr r1, r1, #(0xF << 20)
  str r1, [r0]
  dsb
  isb
  bl __libc_init_array
  bl main
  bl lidarwx_exit
7:
  b 7b
  .size Reset_Handler, . - Reset_Handler

  .thumb_func
  .type Fault_Handler, %function
Fault_Handler:
  bl lidarwx_fault
8:
  b 8b
  .size Fault_Handler, . - Fault_Handler

/* int lidarwx_semihost(int op, const void* arg): Arm semihosting, r0 = op, r1 = argument. */
  .thumb_func
  .global lidarwx_semihost
  .type lidarwx_semihost, %function
lidarwx_semihost:
  bkpt 0xab
  bx lr
  .size lidarwx_semihost, . - lidarwx_semihost

/* void lidarwx_spin(uint32_t n), n >= 1: subs + bne per turn, then bx lr: 2 * n + 1
 * instructions, 2 * n + 2 with the caller's bl. */
  .thumb_func
  .global lidarwx_spin
  .type lidarwx_spin, %function
lidarwx_spin:
9:
  subs r0, r0, #1
  bne 9b
  bx lr
  .size lidarwx_spin, . - lidarwx_spin

  .pool

  .section .note.GNU-stack, "", %progbits
