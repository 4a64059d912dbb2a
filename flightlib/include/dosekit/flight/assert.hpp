// DOSEKIT_ASSERT: checks for programming errors (not for bad input, which returns a Status).
// The handler is installable so flight software can route it to its FDIR; the default
// handler spins forever (no abort(), no I/O, which bare metal may not have).
// Context: any; the handler must be async-signal/ISR safe if asserts fire in an ISR.
#pragma once

namespace dosekit::flight {

using AssertHandler = void (*)(const char* expr, const char* file, int line);

/// Installs `handler` (nullptr restores the default); returns the previous one.
AssertHandler set_assert_handler(AssertHandler handler) noexcept;

[[noreturn]] void assert_failed(const char* expr, const char* file, int line) noexcept;

}  // namespace dosekit::flight

#define DOSEKIT_ASSERT(cond) \
  ((cond) ? static_cast<void>(0) : ::dosekit::flight::assert_failed(#cond, __FILE__, __LINE__))
