// The flight dose controller: open, close at dose (with anticipation), vibrator pulses on jam,
// and its fail-safe rules: an invalid estimate closes the gate within invalid_close_ticks, a
// dose not delivered by dose_timeout_s is abandoned with the gate closed.
#include <gtest/gtest.h>

#include <cmath>

#include "dosekit/flight/dose_controller.hpp"

using dosekit::flight::DoseCommand;
using dosekit::flight::DoseController;
using dosekit::flight::Status;

namespace {
template <class T>
DoseController<T> configured(T dose = T(0.01), T lead = T(0)) {
  DoseController<T> c;
  typename DoseController<T>::Config cfg;
  cfg.dose_mass_kg = dose;
  cfg.close_lead_s = lead;
  cfg.vibrator_pulse_s = T(1);
  cfg.vibrator_pause_s = T(0.5);
  cfg.invalid_close_ticks = 3;
  cfg.dose_timeout_s = T(100);
  EXPECT_EQ(c.configure(cfg), Status::ok);
  return c;
}
template <class T>
typename DoseController<T>::Input in(T t, T mass, T flow, bool jammed = false, bool valid = true) {
  typename DoseController<T>::Input i;
  i.t_s = t;
  i.delivered_mass_kg = mass;
  i.flow_kg_s = flow;
  i.jammed = jammed;
  i.estimate_valid = valid;
  return i;
}
}  // namespace

TEST(DoseController, OpensTheGateAndClosesItForGoodAtTheDose) {
  auto c = configured<double>();
  auto cmd = c.update(in(0.0, 0.0, 0.0));
  ASSERT_TRUE(cmd.has_value());
  EXPECT_TRUE(cmd->gate_open);
  EXPECT_FALSE(cmd->done);
  EXPECT_TRUE(c.update(in(1.0, 0.0099, 0.001))->gate_open);
  const DoseCommand at_dose = c.update(in(1.1, 0.0100, 0.001)).value();
  EXPECT_FALSE(at_dose.gate_open);
  EXPECT_TRUE(at_dose.done);
  // Done is final, even if the estimate later dips below the dose.
  EXPECT_FALSE(c.update(in(1.2, 0.0090, 0.0))->gate_open);
}

TEST(DoseController, AnticipatesTheCloseByFlowTimesLead) {
  auto c = configured<double>(0.01, 0.5);
  EXPECT_TRUE(c.update(in(0.0, 0.0094, 0.001))->gate_open);   // 0.0094 + 0.0005 < 0.01
  EXPECT_FALSE(c.update(in(0.1, 0.0096, 0.001))->gate_open);  // 0.0096 + 0.0005 >= 0.01
}

TEST(DoseController, AnInvalidEstimateClosesTheGateWithinTheConfiguredTicks) {
  // invalid_close_ticks = 3: two invalid steps keep the command, the third closes the gate
  // (holding, vibrator off, not done); a valid step reopens it; an invalid estimate that
  // claims the dose is reached never counts as done.
  auto c = configured<float>();
  EXPECT_TRUE(c.update(in(0.0f, 0.0f, 0.0f, true))->vibrator_on);  // jammed: pulsing
  EXPECT_TRUE(c.update(in(0.1f, 0.5f, 0.0f, true, false))->gate_open);
  EXPECT_TRUE(c.update(in(0.2f, 0.5f, 0.0f, true, false))->gate_open);
  EXPECT_EQ(c.invalid_steps(), 2u);
  const DoseCommand closed = c.update(in(0.3f, 0.5f, 0.0f, true, false)).value();
  EXPECT_FALSE(closed.gate_open);
  EXPECT_FALSE(closed.vibrator_on);
  EXPECT_TRUE(closed.holding);
  EXPECT_FALSE(closed.done);
  for (int i = 0; i < 100; ++i) {  // held however long it lasts
    EXPECT_FALSE(c.update(in(0.4f + 0.01f * i, 0.5f, 0.0f, true, false))->gate_open) << i;
  }
  EXPECT_EQ(c.invalid_steps(), 3u);
  const DoseCommand reopened = c.update(in(2.0f, 0.001f, 0.001f)).value();
  EXPECT_TRUE(reopened.gate_open);
  EXPECT_FALSE(reopened.holding);
  EXPECT_EQ(c.invalid_steps(), 0u);
  // Never opened on an invalid estimate: a fresh controller whose first steps are invalid.
  auto d = configured<double>();
  EXPECT_FALSE(d.update(in(0.0, 0.0, 0.0, false, false))->gate_open);
}

TEST(DoseController, ADoseNotDeliveredByTheTimeoutIsAbandonedWithTheGateClosed) {
  auto c = configured<double>();  // dose_timeout_s = 100 from the first step
  EXPECT_TRUE(c.update(in(5.0, 0.0, 0.001))->gate_open);
  EXPECT_TRUE(c.update(in(104.9, 0.005, 0.001))->gate_open);
  const DoseCommand cmd = c.update(in(105.0, 0.005, 0.001)).value();
  EXPECT_FALSE(cmd.gate_open);
  EXPECT_TRUE(cmd.timed_out);
  EXPECT_FALSE(cmd.done);
  // For good: a valid estimate later changes nothing.
  EXPECT_FALSE(c.update(in(106.0, 0.0, 0.001))->gate_open);
  EXPECT_TRUE(c.last().timed_out);
}

TEST(DoseController, PulsesTheVibratorWhileJammed) {
  auto c = configured<double>();
  // 1 s on, 0.5 s off, restarting the cycle at the step that completes it.
  std::vector<bool> on;
  for (int i = 0; i <= 40; ++i) on.push_back(c.update(in(0.1 * i, 0.001, 0.0, true))->vibrator_on);
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(on[static_cast<std::size_t>(i)]) << i;    // 0.0 .. 0.9
  for (int i = 10; i < 15; ++i) EXPECT_FALSE(on[static_cast<std::size_t>(i)]) << i;  // 1.0 .. 1.4
  EXPECT_TRUE(on[15]);                                                // 1.5: the next pulse
  EXPECT_EQ(c.vibrator_pulses(), 3u);                                 // started at 0, 1.5, 3.0
  EXPECT_FALSE(c.update(in(4.1, 0.001, 0.001, false))->vibrator_on);  // jam over: off
  EXPECT_TRUE(c.last().gate_open);
}

TEST(DoseController, NeverPulsesWithoutAVibrator) {
  DoseController<double> c;
  DoseController<double>::Config cfg;
  cfg.dose_mass_kg = 0.01;
  cfg.dose_timeout_s = 60.0;
  cfg.use_vibrator = false;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(c.update(in(0.1 * i, 0.0, 0.0, true))->vibrator_on);
}

TEST(DoseController, RejectsBadConfigurationUnconfiguredUseAndTimeGoingBack) {
  DoseController<double> c;
  EXPECT_EQ(c.update(in(0.0, 0.0, 0.0)).error(), Status::not_configured);
  DoseController<double>::Config cfg;
  EXPECT_EQ(c.configure(cfg), Status::invalid_parameter);  // dose 0
  cfg.dose_mass_kg = NAN;
  EXPECT_EQ(c.configure(cfg), Status::invalid_parameter);
  cfg.dose_mass_kg = 0.01;
  EXPECT_EQ(c.configure(cfg), Status::invalid_parameter);  // no dose timeout given
  cfg.dose_timeout_s = 60.0;
  cfg.invalid_close_ticks = 0;
  EXPECT_EQ(c.configure(cfg), Status::invalid_parameter);
  cfg.invalid_close_ticks = 5;
  cfg.close_lead_s = -1.0;
  EXPECT_EQ(c.configure(cfg), Status::invalid_parameter);
  cfg.close_lead_s = 0.0;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  ASSERT_TRUE(c.update(in(1.0, 0.0, 0.0)).has_value());
  EXPECT_EQ(c.update(in(0.5, 0.0, 0.0)).error(), Status::invalid_parameter);
  EXPECT_EQ(c.update(in(2.0, std::nan(""), 0.0)).error(), Status::invalid_parameter);
  EXPECT_TRUE(c.last().gate_open);  // the previous command stands
}
