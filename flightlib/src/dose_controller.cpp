// Dose controller (see dose_controller.hpp): a state machine (idle -> dosing <-> holding ->
// done | timed out) with a vibrator pulse train while jammed.
#include "dosekit/flight/dose_controller.hpp"

#include <cmath>

namespace dosekit::flight {
namespace {
template <class T>
[[nodiscard]] bool finite(T v) noexcept {
  return std::isfinite(v);
}
}  // namespace

template <class T>
Status DoseController<T>::configure(const Config& config) noexcept {
  const Config& c = config;
  if (!finite(c.dose_mass_kg) || !(c.dose_mass_kg > T(0)) || !finite(c.close_lead_s) ||
      c.close_lead_s < T(0) || !finite(c.vibrator_pulse_s) || !(c.vibrator_pulse_s > T(0)) ||
      !finite(c.vibrator_pause_s) || c.vibrator_pause_s < T(0) || c.invalid_close_ticks < 1 ||
      !finite(c.dose_timeout_s) || !(c.dose_timeout_s > T(0))) {
    return Status::invalid_parameter;
  }
  m_cfg = config;
  m_configured = true;
  m_started = false;
  m_in_pulse_cycle = false;
  m_pulses = 0;
  m_invalid_steps = 0;
  m_cmd = DoseCommand{};
  return Status::ok;
}

template <class T>
Result<DoseCommand> DoseController<T>::update(const Input& in) noexcept {
  if (!m_configured) return fail(Status::not_configured);
  if (!finite(in.t_s) || !finite(in.delivered_mass_kg) || !finite(in.flow_kg_s) ||
      (m_started && in.t_s < m_last_t)) {
    return fail(Status::invalid_parameter);
  }
  if (!m_started) m_first_t = in.t_s;
  m_started = true;
  m_last_t = in.t_s;
  if (m_cmd.done || m_cmd.timed_out) return m_cmd;
  m_invalid_steps = in.estimate_valid ? 0U : m_invalid_steps + 1U;
  if (in.t_s - m_first_t >= m_cfg.dose_timeout_s) {
    m_cmd = DoseCommand{false, false, false, false, true};
    m_in_pulse_cycle = false;
    return m_cmd;
  }

  // Close at dose. A negative flow estimate never delays the close.
  const T flow = in.flow_kg_s > T(0) ? in.flow_kg_s : T(0);
  if (in.estimate_valid && in.delivered_mass_kg + flow * m_cfg.close_lead_s >= m_cfg.dose_mass_kg) {
    m_cmd = DoseCommand{false, false, true};
    m_in_pulse_cycle = false;
    return m_cmd;
  }

  if (m_invalid_steps >= m_cfg.invalid_close_ticks) {
    m_invalid_steps = m_cfg.invalid_close_ticks;  // saturate: no wrap however long it lasts
    m_cmd = DoseCommand{false, false, false, true, false};
    m_in_pulse_cycle = false;
    return m_cmd;
  }
  if (!in.estimate_valid) return m_cmd;  // not yet closed, not opened or pulsed on a guess
  m_cmd.holding = false;
  m_cmd.gate_open = true;
  if (in.jammed && m_cfg.use_vibrator) {
    if (!m_in_pulse_cycle) {
      m_in_pulse_cycle = true;
      m_cycle_start_s = in.t_s;
      ++m_pulses;
    }
    T phase = in.t_s - m_cycle_start_s;
    const T period = m_cfg.vibrator_pulse_s + m_cfg.vibrator_pause_s;
    if (phase >= period) {  // next pulse: restart the cycle at this step (bounded: no loop)
      m_cycle_start_s = in.t_s;
      phase = T(0);
      ++m_pulses;
    }
    m_cmd.vibrator_on = phase < m_cfg.vibrator_pulse_s;
  } else {
    m_in_pulse_cycle = false;
    m_cmd.vibrator_on = false;
  }
  return m_cmd;
}

template class DoseController<float>;
template class DoseController<double>;

}  // namespace dosekit::flight
