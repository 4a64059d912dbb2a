// Error values of flightlib: every fallible entry point returns Result<T> = expected<T, Status>.
// Context: any (pure data, no state).
#pragma once

#include <cstdint>
#include <expected>

namespace dosekit::flight {

/// Why a flightlib call produced no value. Never NaN or inf on output: this instead.
enum class Status : std::uint8_t {
  ok = 0,
  invalid_parameter,  ///< an input is NaN, inf, zero or negative where it must be positive
  out_of_domain,      ///< inputs are valid numbers but outside the model's domain (e.g. d >= a)
  layer_exited,       ///< DLA: the tracked layer has already left the hopper at this time
  not_converged,      ///< an iterative solve hit its iteration bound
  stale_input,        ///< sensor data too old or marked invalid
  implausible_input,  ///< sensor data fails plausibility (spike, mass decreasing, NaN)
  capacity_exceeded,  ///< a fixed-capacity container is full
  buffer_too_small,   ///< caller-provided buffer cannot hold the result
  malformed,          ///< an encoded packet is malformed (header, length)
  bad_crc,            ///< packet CRC mismatch
  unknown_apid,       ///< packet APID not registered
  not_configured,     ///< update() before a successful configure()
  overflow,           ///< fixed-point result would not fit its range
};

/// Short stable name of a status, for logs and telemetry ("out_of_domain").
[[nodiscard]] constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::invalid_parameter:
      return "invalid_parameter";
    case Status::out_of_domain:
      return "out_of_domain";
    case Status::layer_exited:
      return "layer_exited";
    case Status::not_converged:
      return "not_converged";
    case Status::stale_input:
      return "stale_input";
    case Status::implausible_input:
      return "implausible_input";
    case Status::capacity_exceeded:
      return "capacity_exceeded";
    case Status::buffer_too_small:
      return "buffer_too_small";
    case Status::malformed:
      return "malformed";
    case Status::bad_crc:
      return "bad_crc";
    case Status::unknown_apid:
      return "unknown_apid";
    case Status::not_configured:
      return "not_configured";
    case Status::overflow:
      return "overflow";
  }
  return "unknown";
}

template <class T>
using Result = std::expected<T, Status>;

/// Shorthand for the error branch: `return fail(Status::out_of_domain);`
[[nodiscard]] constexpr std::unexpected<Status> fail(Status s) noexcept {
  return std::unexpected<Status>(s);
}

}  // namespace dosekit::flight
