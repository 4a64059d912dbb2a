// Arm semihosting calls (BKPT 0xAB on M-profile) and integer formatting; see semihosting.hpp.
#include "semihosting.hpp"

namespace dosekit::baremetal {
namespace {

// Operation numbers and the exit reason from the Arm semihosting specification (v3.0).
constexpr std::uint32_t kSysOpen = 0x01;
constexpr std::uint32_t kSysWriteC = 0x03;
constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysWrite = 0x05;
constexpr std::uint32_t kSysRead = 0x06;
constexpr std::uint32_t kSysGetCmdline = 0x15;
constexpr std::uint32_t kSysExit = 0x18;
constexpr std::uint32_t kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;
constexpr std::uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023;

std::uint32_t semihost(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write(const char* text) noexcept {
  semihost(kSysWrite0, text);
}

void write_char(char c) noexcept {
  semihost(kSysWriteC, &c);
}

int open(const char* path, std::uint32_t mode) noexcept {
  std::uint32_t length = 0;
  while (path[length] != '\0') ++length;
  const std::uint32_t block[3] = {reinterpret_cast<std::uintptr_t>(path), mode, length};
  return static_cast<int>(semihost(kSysOpen, block));
}

long read(int handle, void* buffer, std::uint32_t size) noexcept {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle),
                                  reinterpret_cast<std::uintptr_t>(buffer), size};
  const std::uint32_t not_read = semihost(kSysRead, block);  // bytes left unread
  if (not_read > size) return -1;
  return static_cast<long>(size - not_read);
}

bool write_bytes(int handle, const void* buffer, std::uint32_t size) noexcept {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle),
                                  reinterpret_cast<std::uintptr_t>(buffer), size};
  return semihost(kSysWrite, block) == 0;  // bytes left unwritten
}

bool command_line(char* buffer, std::uint32_t size) noexcept {
  std::uint32_t block[2] = {reinterpret_cast<std::uintptr_t>(buffer), size};
  return semihost(kSysGetCmdline, block) == 0 && block[1] < size;
}

unsigned format_unsigned(std::uint64_t value, char* buffer) noexcept {
  char reversed[20];  // 2^64 - 1 has 20 digits
  unsigned n = 0;
  do {
    reversed[n++] = static_cast<char>('0' + static_cast<int>(value % 10U));
    value /= 10U;
  } while (value != 0U);
  for (unsigned i = 0; i < n; ++i) {
    buffer[i] = reversed[n - 1U - i];
  }
  buffer[n] = '\0';
  return n;
}

void write_unsigned(std::uint64_t value) noexcept {
  char buffer[21];
  format_unsigned(value, buffer);
  write(buffer);
}

void write_signed(std::int64_t value) noexcept {
  if (value < 0) {
    write_char('-');
    // Negate in unsigned arithmetic: well defined for INT64_MIN too.
    write_unsigned(0U - static_cast<std::uint64_t>(value));
  } else {
    write_unsigned(static_cast<std::uint64_t>(value));
  }
}

void write_hex(std::uint32_t value) noexcept {
  char buffer[11] = {'0', 'x'};
  for (int i = 0; i < 8; ++i) {
    const std::uint32_t nibble = (value >> (28 - 4 * i)) & 0xFU;
    buffer[2 + i] = static_cast<char>(nibble < 10U ? '0' + nibble : 'a' + (nibble - 10U));
  }
  buffer[10] = '\0';
  write(buffer);
}

void exit(int code) noexcept {
  // SYS_EXIT_EXTENDED takes a two-word block {reason, exit code} (QEMU: exit(code)).
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  semihost(kSysExitExtended, block);
  // Only reached on a host without the extension: AArch32 SYS_EXIT takes the reason itself.
  semihost(kSysExit, reinterpret_cast<const void*>(code == 0 ? kAdpStoppedApplicationExit
                                                             : kAdpStoppedRunTimeErrorUnknown));
  for (;;) {
  }
}

}  // namespace dosekit::baremetal
