// Consumer of the installed flightlib: one Kirya evaluation per scalar type through the
// installed headers and library. Exit 0 when all three agree with the double result.
#include <dosekit/flight/fixed_point.hpp>
#include <dosekit/flight/kirya.hpp>

#include <cstdio>

namespace fl = dosekit::flight;

template <class T>
double kirya_q() {
  const fl::Result<fl::KiryaFlow<T>> f = fl::kirya_flow(fl::KiryaParams<T>{});
  return f ? fl::to_double(f->Q_m2_s) : -1.0;
}

int main() {
  const double qd = kirya_q<double>();
  const double qf = kirya_q<float>();
  const double qx = kirya_q<fl::Fix64>();
  std::printf("Q double %.9g float %.9g Fix64 %.9g\n", qd, qf, qx);
  const auto close = [qd](double q) { return q > 0.0 && (q - qd) * (q - qd) < 1e-10 * qd * qd; };
  return qd > 0.0 && close(qf) && close(qx) ? 0 : 1;
}
