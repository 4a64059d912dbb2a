// Flight tables: a ground reference table (flow rate against gravity, <= 64 points) held in
// fixed memory and interpolated monotonically with Fritsch-Carlson PCHIP, so the interpolant
// never overshoots the two table values around it. Outside the table it clamps to the end
// value and says so. T = float, double or Fix64 (table values are converted once, at configure).
// Context: configure() at start-up; eval() from any task (const, no state).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <span>

#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

inline constexpr std::size_t kMaxTablePoints = 64;

/// A value with the status it was obtained under (ok, or out_of_domain when clamped; the value
/// is still usable then). invalid_parameter comes with value 0.
template <Scalar T>
struct Sampled {
  T value{};
  Status status = Status::ok;
};

/// Non-owning view of a configured table (abscissae x, ordinates y, PCHIP slopes d), as used by
/// FlowPrior. The FlowTable it came from must outlive it.
template <Scalar T>
struct FlowTableView {
  std::span<const T> x;  ///< gravity (m/s^2), strictly increasing
  std::span<const T> y;  ///< mass rate (kg/s)
  std::span<const T> d;  ///< dy/dx at the nodes (kg/s per m/s^2)

  [[nodiscard]] bool valid() const noexcept {
    return x.size() >= 2 && y.size() == x.size() && d.size() == x.size();
  }

  /// The full check, O(n) (n <= 64; FlowPrior::table runs it once): invalid_parameter when
  /// the spans disagree in size or hold fewer than 2 nodes, a value is not finite, or g is not
  /// strictly increasing (a repeated g would divide by zero in eval, a decreasing one would
  /// break its binary search); capacity_exceeded beyond kMaxTablePoints.
  [[nodiscard]] Status check() const noexcept {
    if (!valid()) return Status::invalid_parameter;
    if (x.size() > kMaxTablePoints) return Status::capacity_exceeded;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!is_finite(x[i]) || !is_finite(y[i]) || !is_finite(d[i]))
        return Status::invalid_parameter;
      if (i > 0 && !(x[i] > x[i - 1])) return Status::invalid_parameter;
    }
    return Status::ok;
  }

  /// PCHIP value at `x_query`; clamps to the first/last value outside [x0, xn] (out_of_domain).
  [[nodiscard]] Sampled<T> eval(T x_query) const noexcept {
    if (!valid() || !is_finite(x_query)) return {T{}, Status::invalid_parameter};  // NaN / NaR
    const std::size_t n = x.size();
    if (x_query <= x[0]) return {y[0], x_query < x[0] ? Status::out_of_domain : Status::ok};
    if (x_query >= x[n - 1]) {
      return {y[n - 1], x_query > x[n - 1] ? Status::out_of_domain : Status::ok};
    }
    // Binary search: at most log2(64) = 6 steps. Invariant x[lo] <= x_query < x[hi].
    std::size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (x[mid] <= x_query) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    const T h = x[hi] - x[lo];
    const T s = (x_query - x[lo]) / h;
    const T one = from_double<T>(1.0), two = from_double<T>(2.0), three = from_double<T>(3.0);
    const T s2 = s * s, s3 = s2 * s;
    // Cubic Hermite basis on [x_lo, x_hi].
    const T h00 = two * s3 - three * s2 + one;
    const T h10 = s3 - two * s2 + s;
    const T h01 = three * s2 - two * s3;
    const T h11 = s3 - s2;
    // Between y[lo] and y[hi] by construction of the slopes (see FlowTable), up to rounding.
    return {h00 * y[lo] + h10 * h * d[lo] + h01 * y[hi] + h11 * h * d[hi], Status::ok};
  }
};

/// Fixed-capacity monotone table. Fritsch-Carlson: node slopes are the weighted harmonic mean
/// of the neighbouring secant slopes (0 where they differ in sign), so on every interval
/// d_k/delta and d_{k+1}/delta lie in [0, 3], which is sufficient for the Hermite cubic to be
/// monotone there (Fritsch & Carlson 1980), i.e. it stays between the two node values.
template <Scalar T, std::size_t N = kMaxTablePoints>
class FlowTable {
  static_assert(N >= 2 && N <= kMaxTablePoints, "a flight table holds 2..64 points");

 public:
  /// Loads the table. Errors: invalid_parameter (sizes differ, < 2 points, a value not finite,
  /// g <= 0, rate < 0, g not strictly increasing), capacity_exceeded (more than N points),
  /// overflow (Fix64 only: a value or slope outside Q31.32).
  [[nodiscard]] Status configure(std::span<const double> g_m_s2,
                                 std::span<const double> rate_kg_s) noexcept {
    m_n = 0;
    if (g_m_s2.size() != rate_kg_s.size() || g_m_s2.size() < 2) return Status::invalid_parameter;
    if (g_m_s2.size() > N) return Status::capacity_exceeded;
    for (std::size_t i = 0; i < g_m_s2.size(); ++i) {
      if (!std::isfinite(g_m_s2[i]) || !std::isfinite(rate_kg_s[i]) || g_m_s2[i] <= 0.0 ||
          rate_kg_s[i] < 0.0 || (i > 0 && !(g_m_s2[i] > g_m_s2[i - 1]))) {
        return Status::invalid_parameter;
      }
    }
    const std::size_t n = g_m_s2.size();
    for (std::size_t i = 0; i < n; ++i) {
      m_x[i] = from_double<T>(g_m_s2[i]);
      m_y[i] = from_double<T>(rate_kg_s[i]);
      if (!is_finite(m_x[i]) || !is_finite(m_y[i])) return Status::overflow;  // Fix64 range
    }
    for (std::size_t i = 1; i < n; ++i) {
      if (!(m_x[i] > m_x[i - 1])) return Status::invalid_parameter;  // collapsed in T
    }
    compute_slopes(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!is_finite(m_d[i])) return Status::overflow;  // Fix64: a secant slope out of range
    }
    m_n = n;
    return Status::ok;
  }

  [[nodiscard]] bool configured() const noexcept { return m_n >= 2; }
  [[nodiscard]] std::size_t size() const noexcept { return m_n; }

  [[nodiscard]] FlowTableView<T> view() const noexcept {
    return {std::span<const T>(m_x.data(), m_n), std::span<const T>(m_y.data(), m_n),
            std::span<const T>(m_d.data(), m_n)};
  }

  /// Rate (kg/s) at gravity g (m/s^2); see FlowTableView::eval. Not configured: invalid_parameter.
  [[nodiscard]] Sampled<T> eval(T g_m_s2) const noexcept { return view().eval(g_m_s2); }

 private:
  static T edge_slope(T h0, T h1, T del0, T del1) noexcept {
    // Three-point end formula with the shape-preserving limits of Fritsch-Carlson/Moler.
    const T two = from_double<T>(2.0), three = from_double<T>(3.0), zero{};
    T d = ((two * h0 + h1) * del0 - h0 * del1) / (h0 + h1);
    if ((d > zero) != (del0 > zero) || del0 == zero) {
      d = zero;
    } else if ((del0 > zero) != (del1 > zero)) {
      const T lim = three * del0;
      if ((d > zero && d > lim) || (d < zero && d < lim)) d = lim;
    }
    return d;
  }

  void compute_slopes(std::size_t n) noexcept {
    std::array<T, N> h{}, del{};
    const T zero{};
    for (std::size_t i = 0; i + 1 < n; ++i) {
      h[i] = m_x[i + 1] - m_x[i];
      del[i] = (m_y[i + 1] - m_y[i]) / h[i];
    }
    if (n == 2) {
      m_d[0] = m_d[1] = del[0];  // a straight line
      return;
    }
    for (std::size_t k = 1; k + 1 < n; ++k) {
      if (del[k - 1] == zero || del[k] == zero || (del[k - 1] > zero) != (del[k] > zero)) {
        m_d[k] = zero;  // local extremum or flat: zero slope keeps the curve between the nodes
      } else {
        const T two = from_double<T>(2.0);
        const T w1 = two * h[k] + h[k - 1];
        const T w2 = h[k] + two * h[k - 1];
        m_d[k] = (w1 + w2) / (w1 / del[k - 1] + w2 / del[k]);
      }
    }
    m_d[0] = edge_slope(h[0], h[1], del[0], del[1]);
    m_d[n - 1] = edge_slope(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
  }

  std::array<T, N> m_x{}, m_y{}, m_d{};
  std::size_t m_n = 0;
};

}  // namespace dosekit::flight
