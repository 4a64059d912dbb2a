// A gravity-magnitude profile g(t) along the hopper axis: fixed-capacity storage
// (GravityProfile<T, N>) and a capacity-free view (GravityProfileView<T>) that models take.
// g(t) is piecewise linear between points, held at the first value before the first point and
// at the last value after the last point. Points: strictly increasing finite times, finite g >= 0.
// Context: push_back from one task at a time; views and g_at are reentrant and ISR-safe.
#pragma once

#include <cstddef>
#include <span>

#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

template <Scalar T>
struct GravityProfileView {
  std::span<const T> t_s;     ///< point times (s), strictly increasing
  std::span<const T> g_m_s2;  ///< gravity at those times (m/s^2), >= 0; same size as t_s
};

/// ok when the view has >= 1 point, equal sizes, finite values, increasing times and g >= 0.
template <Scalar T>
[[nodiscard]] Status validate_profile(const GravityProfileView<T>& v) noexcept {
  if (v.t_s.empty() || v.t_s.size() != v.g_m_s2.size()) return Status::invalid_parameter;
  const T zero = from_double<T>(0.0);
  for (std::size_t i = 0; i < v.t_s.size(); ++i) {
    if (!is_finite(v.t_s[i]) || !is_finite(v.g_m_s2[i]) || v.g_m_s2[i] < zero) {
      return Status::invalid_parameter;
    }
    if (i > 0 && !(v.t_s[i - 1] < v.t_s[i])) return Status::invalid_parameter;
  }
  return Status::ok;
}

/// g(t) of a valid profile (see the file comment for the extrapolation rule).
template <Scalar T>
[[nodiscard]] T profile_g_at(const GravityProfileView<T>& v, T t_s) noexcept {
  const std::size_t n = v.t_s.size();
  if (!(t_s > v.t_s[0])) return v.g_m_s2[0];
  if (!(t_s < v.t_s[n - 1])) return v.g_m_s2[n - 1];
  std::size_t i = 1;
  while (i < n - 1 && !(t_s < v.t_s[i])) ++i;  // bounded by n
  const T w = (t_s - v.t_s[i - 1]) / (v.t_s[i] - v.t_s[i - 1]);
  return v.g_m_s2[i - 1] + (v.g_m_s2[i] - v.g_m_s2[i - 1]) * w;
}

template <Scalar T, std::size_t N>
class GravityProfile {
 public:
  static_assert(N >= 1, "a profile holds at least one point");

  /// Appends a point. invalid_parameter: non-finite, g < 0 or t not after the previous point;
  /// capacity_exceeded: N points already.
  [[nodiscard]] Status push_back(T t_s, T g_m_s2) noexcept {
    if (m_size == N) return Status::capacity_exceeded;
    if (!is_finite(t_s) || !is_finite(g_m_s2) || g_m_s2 < from_double<T>(0.0)) {
      return Status::invalid_parameter;
    }
    if (m_size > 0 && !(m_t[m_size - 1] < t_s)) return Status::invalid_parameter;
    m_t[m_size] = t_s;
    m_g[m_size] = g_m_s2;
    ++m_size;
    return Status::ok;
  }
  void clear() noexcept { m_size = 0; }
  [[nodiscard]] std::size_t size() const noexcept { return m_size; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return N; }
  [[nodiscard]] GravityProfileView<T> view() const noexcept {
    return {std::span<const T>(m_t, m_size), std::span<const T>(m_g, m_size)};
  }

 private:
  T m_t[N]{};
  T m_g[N]{};
  std::size_t m_size = 0;
};

extern template Status validate_profile<float>(const GravityProfileView<float>&) noexcept;
extern template Status validate_profile<double>(const GravityProfileView<double>&) noexcept;
extern template Status validate_profile<Fix64>(const GravityProfileView<Fix64>&) noexcept;
extern template float profile_g_at<float>(const GravityProfileView<float>&, float) noexcept;
extern template double profile_g_at<double>(const GravityProfileView<double>&, double) noexcept;
extern template Fix64 profile_g_at<Fix64>(const GravityProfileView<Fix64>&, Fix64) noexcept;

}  // namespace dosekit::flight
