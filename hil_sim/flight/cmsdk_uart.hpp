// Polled driver of the Arm CMSDK APB UART (Arm DDI 0479, Cortex-M System Design Kit TRM,
// "UART"), the serial port of the MPS2 boards: UART0 of MPS2-AN500 at 0x40004000, its RX
// interrupt on IRQ 0 (QEMU hw/arm/mps2.c). One byte of holding register each way, no FIFO.
// The RX wait sleeps in WFI with interrupts masked (PRIMASK): a pending RX interrupt wakes the
// core without taking an exception, so the image needs no vector beyond the 16 system ones.
// Built with DOSEKIT_UART_POLL, read() busy-waits on STATE instead (the comparison of
// docs/hil.md, "Processor in the loop": slower under QEMU, whose vCPU then competes with its
// own I/O thread). Context: thread mode, one task; not reentrant. On the flight board this file
// is what changes (docs/flight-integration.md, "6. The flight image and porting it").
#pragma once

#include <cstdint>

namespace dosekit::m7 {

class CmsdkUart {
 public:
  static constexpr std::uintptr_t kUart0Base = 0x40004000U;
  static constexpr unsigned kUart0RxIrq = 0;

  explicit constexpr CmsdkUart(std::uintptr_t base, unsigned rx_irq) noexcept
      : m_base(base), m_rx_irq(rx_irq) {}

  /// TX and RX on, RX interrupt on (for WFI), baud divisor `bauddiv` (>= 16; QEMU ignores
  /// the rate but refuses to transmit below 16).
  void init(std::uint32_t bauddiv) const noexcept {
    __asm__ volatile("cpsid i" ::: "memory");  // masked: pending IRQs only wake WFI
    reg(kBaudDiv) = bauddiv;
    reg(kIntStatus) = kRxInt | kTxInt;  // write 1 to clear
    reg(kCtrl) = kTxEnable | kRxEnable | kRxIntEnable;
    nvic_iser() = 1U << m_rx_irq;
  }
  /// Blocks (in WFI) until a byte arrives.
  [[nodiscard]] std::uint8_t read() const noexcept {
    while ((reg(kState) & kRxFull) == 0) {
#ifndef DOSEKIT_UART_POLL
      __asm__ volatile("wfi" ::: "memory");
#endif
    }
    const auto b = static_cast<std::uint8_t>(reg(kData) & 0xFFU);
    reg(kIntStatus) = kRxInt;      // the UART's interrupt line
    nvic_icpr() = 1U << m_rx_irq;  // and the NVIC's pending bit
    return b;
  }
  /// Busy-waits for the holding register, then writes one byte.
  void write(std::uint8_t b) const noexcept {
    while ((reg(kState) & kTxFull) != 0) {
    }
    reg(kData) = b;
  }

 private:
  static constexpr std::uintptr_t kData = 0x00, kState = 0x04, kCtrl = 0x08, kIntStatus = 0x0C,
                                  kBaudDiv = 0x10;
  static constexpr std::uint32_t kTxFull = 1U << 0, kRxFull = 1U << 1;
  static constexpr std::uint32_t kTxEnable = 1U << 0, kRxEnable = 1U << 1, kRxIntEnable = 1U << 3;
  static constexpr std::uint32_t kTxInt = 1U << 0, kRxInt = 1U << 1;

  [[nodiscard]] volatile std::uint32_t& reg(std::uintptr_t offset) const noexcept {
    return *reinterpret_cast<volatile std::uint32_t*>(m_base + offset);
  }
  // Armv7-M NVIC set-enable / clear-pending registers of IRQs 0..31 (Armv7-M ARM, B3.4).
  [[nodiscard]] static volatile std::uint32_t& nvic_iser() noexcept {
    return *reinterpret_cast<volatile std::uint32_t*>(0xE000E100U);
  }
  [[nodiscard]] static volatile std::uint32_t& nvic_icpr() noexcept {
    return *reinterpret_cast<volatile std::uint32_t*>(0xE000E280U);
  }

  std::uintptr_t m_base;
  unsigned m_rx_irq;
};

}  // namespace dosekit::m7
