// The simple dose controller of the HIL flight side: open the gate, close it when the dose
// is (about to be) delivered, pulse the piezo vibrator while the estimator reports a jam.
// Fail-safe rules (the gate is the only actuator that can over-dose, so every doubt shuts it):
//  - invalid_close_ticks consecutive steps with estimate_valid false (stale, implausible, time
//    fault, not started) close the gate and stop the vibrator (holding); the first valid step
//    releases the hold. An invalid estimate never closes "at dose" and never opens the gate.
//  - dose_timeout_s after the first step, a dose not delivered is abandoned: gate closed for
//    good (timed_out), whatever the estimate says afterwards.
// Lifecycle: configure(Config) -> Status, then update(Input) once per control step.
// Context: one task (not reentrant); no heap, no exceptions, bounded work per call.
#pragma once

#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

/// Commanded actuator state of one control step.
struct DoseCommand {
  bool gate_open = false;
  bool vibrator_on = false;
  bool done = false;       ///< the dose is delivered, gate closed for good
  bool holding = false;    ///< gate closed: the estimate has been invalid too long
  bool timed_out = false;  ///< gate closed for good: dose_timeout_s passed without the dose
};

template <class T>
class DoseController {
 public:
  struct Config {
    T dose_mass_kg = T(0);             ///< commanded dose (kg), > 0
    T close_lead_s = T(0);             ///< close when mass + flow * lead >= dose (s), >= 0: covers
                                       ///< the command latency and the grains still falling
    T vibrator_pulse_s = T(1);         ///< vibrator on-time of one pulse (s), > 0
    T vibrator_pause_s = T(0.5);       ///< off-time between pulses (s), >= 0
    bool use_vibrator = true;          ///< false: never pulse (a station without one)
    unsigned invalid_close_ticks = 5;  ///< invalid steps in a row that close the gate, >= 1
    T dose_timeout_s = T(0);           ///< > 0, required: abandon a dose not delivered by then (s)
  };

  struct Input {
    T t_s = T(0);                 ///< control step time (s), non-decreasing
    T delivered_mass_kg = T(0);   ///< estimated delivered mass (kg)
    T flow_kg_s = T(0);           ///< estimated mass flow (kg/s)
    bool estimate_valid = false;  ///< mass/flow are usable (not stale, not implausible)
    bool jammed = false;          ///< estimator health says "jammed"
  };

  /// invalid_parameter when a field is non-finite or out of its stated range (dose_timeout_s
  /// has no default: 0 is refused).
  [[nodiscard]] Status configure(const Config& config) noexcept;

  /// Next actuator state. not_configured before configure(); invalid_parameter for
  /// non-finite input or time going backwards (the previous command is kept then).
  [[nodiscard]] Result<DoseCommand> update(const Input& in) noexcept;

  [[nodiscard]] const DoseCommand& last() const noexcept { return m_cmd; }
  [[nodiscard]] unsigned vibrator_pulses() const noexcept { return m_pulses; }
  /// Consecutive steps with an invalid estimate so far (0 after a valid one).
  [[nodiscard]] unsigned invalid_steps() const noexcept { return m_invalid_steps; }

 private:
  Config m_cfg{};
  bool m_configured = false;
  bool m_started = false;
  T m_last_t = T(0);
  T m_first_t = T(0);
  unsigned m_invalid_steps = 0;
  bool m_in_pulse_cycle = false;
  T m_cycle_start_s = T(0);
  unsigned m_pulses = 0;
  DoseCommand m_cmd{};
};

extern template class DoseController<float>;
extern template class DoseController<double>;

}  // namespace dosekit::flight
