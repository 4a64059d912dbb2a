// Explicit instantiations of the flow models for float, double and Fix64, so flightlib ships
// object code for every entry point (and the no-heap nm test can inspect it).
#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/gravity_profile.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/material.hpp"

namespace dosekit::flight {

#define DOSEKIT_MODELS_INSTANTIATE(T)                                                              \
  template Result<T> bulk_density<T>(const Material<T>&) noexcept;                                 \
  template Result<KiryaFlow<T>> kirya_flow<T>(const KiryaParams<T>&) noexcept;                     \
  template Result<T> kirya_exit_velocity<T>(const KiryaParams<T>&, T) noexcept;                    \
  template Result<OrificeRate<T>> kirya_orifice_rate<T>(const KiryaParams<T>&, T,                  \
                                                        const Material<T>&) noexcept;              \
  template Result<T> kirya_ratio_same_mu<T>(T, T) noexcept;                                        \
  template Result<T> kirya_ratio_ref_mu<T>(const KiryaParams<T>&, T, T) noexcept;                  \
  template Result<T> beverloo_mass_rate<T>(const BeverlooParams<T>&, const Material<T>&) noexcept; \
  template Result<DlaConfig<T>> dla_configure<T>(const DlaParams<T>&) noexcept;                    \
  template Result<DlaState<T>> dla_state<T>(const DlaConfig<T>&, T) noexcept;                      \
  template Result<T> dla_empty_time<T>(const DlaConfig<T>&) noexcept;                              \
  template Status validate_profile<T>(const GravityProfileView<T>&) noexcept;                      \
  template T profile_g_at<T>(const GravityProfileView<T>&, T) noexcept;                            \
  template Result<SqrtGravityRate<T>> kirya_rate_model<T>(const KiryaParams<T>&, T,                \
                                                          const Material<T>&) noexcept;            \
  template Result<SqrtGravityRate<T>> beverloo_rate_model<T>(const BeverlooParams<T>&,             \
                                                             const Material<T>&) noexcept;         \
  template Result<T> time_to_deliver<T>(const GravityProfileView<T>&, const SqrtGravityRate<T>&,   \
                                        T, T) noexcept;

DOSEKIT_MODELS_INSTANTIATE(float)
DOSEKIT_MODELS_INSTANTIATE(double)
DOSEKIT_MODELS_INSTANTIATE(Fix64)
#undef DOSEKIT_MODELS_INSTANTIATE

}  // namespace dosekit::flight
