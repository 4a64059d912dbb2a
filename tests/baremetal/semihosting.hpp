// Arm semihosting for the bare-metal images: text out (SYS_WRITE0/SYS_WRITEC), the exit status
// (SYS_EXIT_EXTENDED), host files (SYS_OPEN/SYS_READ/SYS_WRITE: the flight image's bulk link
// to the HIL bench) and the command line (SYS_GET_CMDLINE), with integer formatting instead of
// printf (newlib's printf family pulls in _malloc_r through dtoa, and the images stay
// heap-free).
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

/// Opens a host file (SYS_OPEN; `mode` is the specification's 0..11, e.g. kOpenReadBinary).
/// Returns the handle, or -1.
inline constexpr std::uint32_t kOpenReadBinary = 1, kOpenWriteBinary = 5;
[[nodiscard]] int open(const char* path, std::uint32_t mode) noexcept;
/// Reads up to `size` bytes from a handle (SYS_READ; blocks until the host has some). Returns
/// the number read (0 at end of file), or -1 on an error.
[[nodiscard]] long read(int handle, void* buffer, std::uint32_t size) noexcept;
/// Writes `size` bytes to a handle (SYS_WRITE). Returns false when not all were written.
[[nodiscard]] bool write_bytes(int handle, const void* buffer, std::uint32_t size) noexcept;
/// The command line the host gives the image (SYS_GET_CMDLINE; QEMU: the
/// `-semihosting-config arg=` words joined by spaces), NUL-terminated in `buffer`. False when
/// the host has none or it does not fit.
[[nodiscard]] bool command_line(char* buffer, std::uint32_t size) noexcept;

/// Formats `value` in decimal into `buffer` (at least 21 bytes), NUL-terminated; returns the
/// number of digits written. Kept separate from write_unsigned() so it can be checked alone.
unsigned format_unsigned(std::uint64_t value, char* buffer) noexcept;

}  // namespace dosekit::baremetal
