// Arm semihosting for the bare-metal test image: text out (SYS_WRITE0/SYS_WRITEC) and the exit
// status (SYS_EXIT_EXTENDED), with integer formatting instead of printf (newlib's printf family
// pulls in _malloc_r through dtoa, and the image must stay heap-free).
// Context: thread mode only (semihosting traps into the debugger/QEMU); not reentrant.
#pragma once

#include <cstdint>

namespace dosekit::baremetal {

/// Writes a NUL-terminated string to the host console (SYS_WRITE0).
void write(const char* text) noexcept;
/// Writes one character (SYS_WRITEC).
void write_char(char c) noexcept;
/// Writes `value` in decimal.
void write_unsigned(std::uint64_t value) noexcept;
/// Writes `value` in decimal with a leading '-' when negative.
void write_signed(std::int64_t value) noexcept;
/// Writes `value` as 0x followed by 8 hex digits.
void write_hex(std::uint32_t value) noexcept;

/// Ends the program: QEMU exits with `code` (SYS_EXIT_EXTENDED, ADP_Stopped_ApplicationExit).
/// Falls back to SYS_EXIT (exit status 0 for code 0, 1 otherwise) on hosts without the extension.
[[noreturn]] void exit(int code) noexcept;

/// Formats `value` in decimal into `buffer` (at least 21 bytes), NUL-terminated; returns the
/// number of digits written. Kept separate from write_unsigned() so it can be checked alone.
unsigned format_unsigned(std::uint64_t value, char* buffer) noexcept;

}  // namespace dosekit::baremetal
