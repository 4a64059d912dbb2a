// libFuzzer target for the HIL link-frame decoders (link_frames.hpp): every decoder must reject
// any byte string with malformed, or accept it as a frame that re-encodes to exactly the same
// bytes (the layouts are canonical: exact sizes, flag bits and booleans checked, floats finite).
// A DOSEKIT_ASSERT that fires aborts (the flight handler would spin until the watchdog).
// Build and run: fuzz/CMakeLists.txt, docs/hil.md.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "dosekit/flight/assert.hpp"
#include "dosekit/flight/link_frames.hpp"

namespace {

namespace lk = dosekit::flight::link;
using dosekit::flight::Status;

[[noreturn]] void abort_on_assert(const char*, const char*, int) noexcept {
  std::abort();
}

template <class Frame, class Decode>
void check(std::span<const std::uint8_t> in, Decode decode) {
  const auto f = decode(in);
  if (!f.has_value()) {
    if (f.error() != Status::malformed) std::abort();  // the one verdict for a bad payload
    return;
  }
  std::array<std::uint8_t, 64> out{};
  const auto n = lk::encode(static_cast<const Frame&>(*f), out);
  if (!n.has_value() || *n != in.size() || std::memcmp(out.data(), in.data(), in.size()) != 0) {
    std::abort();  // accepted but not the canonical encoding of what was decoded
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  [[maybe_unused]] static const auto previous =
      dosekit::flight::set_assert_handler(abort_on_assert);
  const std::span<const std::uint8_t> in(data, size);
  check<lk::SensorFrame>(in, lk::decode_sensor_frame);
  check<lk::ClockTick>(in, lk::decode_clock_tick);
  check<lk::Telemetry>(in, lk::decode_telemetry);
  check<lk::ActuatorCommand>(in, lk::decode_actuator_command);
  check<lk::Hello>(in, lk::decode_hello);
  return 0;
}
