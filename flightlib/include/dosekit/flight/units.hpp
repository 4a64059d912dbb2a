// Physical constants shared by every part of dosekit, each defined once here (flightlib is the
// lowest part: the ground side and the bench use these too).
// Context: compile-time constants, any thread.
#pragma once

namespace dosekit::flight {

/// Standard gravity g0 (m/s^2), exact by definition (3rd CGPM, 1901; ISO 80000-3). Every
/// "in units of g0" and every Earth-reference normalisation uses this value.
inline constexpr double kG0 = 9.80665;

}  // namespace dosekit::flight
