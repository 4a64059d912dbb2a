// Footprint probe: an image that calls one model's entry points for one scalar type, built once
// per (model, type) plus a baseline per type that reads the same volatile inputs but calls no
// model. flash/RAM of the model = size(image) - size(baseline) (footprint.cmake), so the table
// counts exactly what linking that model adds: its code, constants and the libm/libgcc helpers
// it pulls in (--gc-sections drops everything else).
// Compile definitions: DOSEKIT_FOOTPRINT_MODEL (0 baseline, 1 kirya, 2 beverloo, 3 dla,
// 4 dose_time, 5 dose_estimator: float/double only) and DOSEKIT_FOOTPRINT_TYPE (1 float,
// 2 double, 3 Fix64). The estimator object is a static, so its state shows up as .bss (RAM).
#include <cstdint>

#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/material.hpp"
#include "dosekit/flight/scalar.hpp"
// Only the probed model's header: 17 images are compiled, and the estimator pulls in Eigen.
#if DOSEKIT_FOOTPRINT_MODEL == 1
#include "dosekit/flight/kirya.hpp"
#elif DOSEKIT_FOOTPRINT_MODEL == 2
#include "dosekit/flight/beverloo.hpp"
#elif DOSEKIT_FOOTPRINT_MODEL == 3
#include "dosekit/flight/dla.hpp"
#elif DOSEKIT_FOOTPRINT_MODEL == 4
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/gravity_profile.hpp"
#elif DOSEKIT_FOOTPRINT_MODEL == 5
#include "dosekit/flight/dose_estimator.hpp"
#endif

namespace fl = dosekit::flight;

#if DOSEKIT_FOOTPRINT_TYPE == 1
using T = float;
#elif DOSEKIT_FOOTPRINT_TYPE == 2
using T = double;
#else
using T = fl::Fix64;
#endif

namespace {

// Inputs the compiler cannot see through (converted with from_double<T>, which every image,
// the baseline included, contains), and a result it must produce.
volatile double g_in[8] = {0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.007, 0.008};
volatile std::int32_t g_sink;

[[gnu::noinline]] T in(int i) {
  return fl::from_double<T>(g_in[i]);
}

template <class R>
void sink(const R& r) {
  g_sink = g_sink + (r.has_value() ? 1 : static_cast<std::int32_t>(r.error()));
}

}  // namespace

int main() {
#if DOSEKIT_FOOTPRINT_MODEL == 1
  fl::KiryaParams<T> p{in(0), in(1), in(2), in(3), in(4), in(5)};
  sink(fl::kirya_flow(p));
  sink(fl::kirya_exit_velocity(p, in(6)));
  sink(fl::kirya_orifice_rate(p, in(7), fl::Material<T>{in(0), in(1)}));
#elif DOSEKIT_FOOTPRINT_MODEL == 2
  fl::BeverlooParams<T> p{in(0), in(1), in(2), in(3), in(4), fl::OrificeShape::circle, in(5)};
  sink(fl::beverloo_mass_rate(p, fl::Material<T>{in(6), in(7)}));
#elif DOSEKIT_FOOTPRINT_MODEL == 3
  const fl::Result<fl::DlaConfig<T> > c =
      fl::dla_configure(fl::DlaParams<T>{in(0), in(1), in(2), in(3), in(4)});
  sink(c);
  if (c) {
    sink(fl::dla_state(*c, in(5)));
    sink(fl::dla_empty_time(*c));
  }
#elif DOSEKIT_FOOTPRINT_MODEL == 4
  const T t[2] = {in(0), in(1)};
  const T g[2] = {in(2), in(3)};
  const fl::GravityProfileView<T> profile{t, g};
  sink(fl::time_to_deliver(profile, fl::SqrtGravityRate<T>{in(4), in(5)}, in(6), in(7)));
#elif DOSEKIT_FOOTPRINT_MODEL == 5
  static fl::DoseEstimator<T> estimator;
  fl::DoseConfig<T> cfg;
  const fl::Result<fl::FlowPrior<T> > prior = fl::FlowPrior<T>::sqrt_law(in(0), in(1));
  sink(prior);
  if (prior) {
    cfg.prior = *prior;
    g_sink = g_sink + static_cast<std::int32_t>(estimator.configure(cfg));
    fl::DoseSample<T> sample;
    sample.t_s = in(2);
    sample.accel_m_s2 = in(3);
    sample.mass_kg = in(4);
    sample.gate_open = true;
    g_sink = g_sink + static_cast<std::int32_t>(estimator.update(sample));
  }
#else
  const T zero = fl::from_double<T>(0.0);
  for (int i = 0; i < 8; ++i) {
    g_sink = g_sink + static_cast<std::int32_t>(in(i) > zero);
  }
#endif
  return 0;
}
