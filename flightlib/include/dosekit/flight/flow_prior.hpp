// The model prior of the dose estimator: the mass flow rate a model predicts at a measured
// gravity. Two forms: an exact square-root law rate = r_ref * sqrt(g / g_ref) (both Kirya eq 18
// and Beverloo are of this form in g, so r_ref comes from either at configuration time), or a
// ground table interpolated monotonically (flow_table.hpp). Context: any task (const after
// construction, no heap). T = float, double or Fix64.
#pragma once

#include <cmath>

#include "dosekit/flight/flow_table.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

template <Scalar T>
class FlowPrior {
 public:
  enum class Kind : std::uint8_t { none, sqrt_law, table };

  FlowPrior() = default;  ///< Kind::none: configure() of an estimator rejects it

  /// rate(g) = rate_ref_kg_s * sqrt(g / g_ref_m_s2). Errors: invalid_parameter unless both are
  /// finite and > 0.
  [[nodiscard]] static Result<FlowPrior> sqrt_law(T rate_ref_kg_s, T g_ref_m_s2) noexcept {
    if (!is_positive(rate_ref_kg_s) || !is_positive(g_ref_m_s2)) {
      return fail(Status::invalid_parameter);
    }
    FlowPrior p;
    p.m_kind = Kind::sqrt_law;
    p.m_rate_ref = rate_ref_kg_s;
    p.m_inv_g_ref = from_double<T>(1.0) / g_ref_m_s2;  // normalise g first: small dynamic range
    return p;
  }

  /// A configured table (its storage must outlive the prior). Errors: those of
  /// FlowTableView::check() (sizes, non-finite values, g not strictly increasing).
  [[nodiscard]] static Result<FlowPrior> table(FlowTableView<T> view) noexcept {
    if (const Status s = view.check(); s != Status::ok) return fail(s);
    FlowPrior p;
    p.m_kind = Kind::table;
    p.m_table = view;
    return p;
  }

  [[nodiscard]] Kind kind() const noexcept { return m_kind; }

  /// Prior mass rate (kg/s) at gravity g along the hopper axis (m/s^2). g <= 0 (grains pushed
  /// away from the orifice) gives 0 with out_of_domain; a table clamps outside its range with
  /// out_of_domain; NaN gives 0 with invalid_parameter.
  [[nodiscard]] Sampled<T> rate_kg_s(T g_m_s2) const noexcept {
    if (!is_finite(g_m_s2) || m_kind == Kind::none) return {T{}, Status::invalid_parameter};
    if (!(g_m_s2 > T{})) return {T{}, Status::out_of_domain};
    if (m_kind == Kind::sqrt_law) return {m_rate_ref * sqrt(g_m_s2 * m_inv_g_ref), Status::ok};
    return m_table.eval(g_m_s2);
  }

 private:
  Kind m_kind = Kind::none;
  T m_rate_ref{};
  T m_inv_g_ref{};
  FlowTableView<T> m_table{};
};

}  // namespace dosekit::flight
