// Beverloo fit of a sweep by gsl_multifit_nlinear (trust region, Levenberg–Marquardt).
#include "dosekit/dem/sweep/fit.hpp"

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/material.hpp"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace dosekit::dem {

double BeverlooGeometry::factor() const {
  // W is linear in C and in sqrt(g), so the factor is flightlib's rate at C = 1, g = 1 m/s^2,
  // with the bulk density given directly (porosity 0).
  flight::BeverlooParams<double> p;
  p.g_m_s2 = 1.0;
  p.D_m = orifice_m;
  p.d_m = grain_diameter_m;
  p.C = 1.0;
  p.k = k;
  p.shape = form;
  p.length_m = slot_length_m;
  const flight::Material<double> bulk{bulk_density_kg_m3, 0.0};
  const flight::Result<double> w = flight::beverloo_mass_rate(p, bulk);
  if (w) return *w;
  if (form == OrificeForm::slot && !(slot_length_m > 0.0)) {
    throw std::invalid_argument("Beverloo fit: slot length must be > 0");
  }
  throw std::invalid_argument("Beverloo fit: need rho_b > 0, D > 0, d > 0, k >= 0 and D > k*d");
}

namespace {

struct FitData {
  const std::vector<RatePoint>* points;
  double factor;
  bool free_exponent;
};

double exponent_of(const gsl_vector* x, const FitData& d) {
  return d.free_exponent ? gsl_vector_get(x, 1) : 0.5;
}

// r_i = C·A·g_i^n − W_i
int residuals(const gsl_vector* x, void* params, gsl_vector* f) {
  const auto& d = *static_cast<FitData*>(params);
  const double c = gsl_vector_get(x, 0);
  const double n = exponent_of(x, d);
  for (std::size_t i = 0; i < d.points->size(); ++i) {
    const RatePoint& p = (*d.points)[i];
    gsl_vector_set(f, i, c * d.factor * std::pow(p.g_m_s2, n) - p.mass_rate_kg_s);
  }
  return GSL_SUCCESS;
}

int jacobian(const gsl_vector* x, void* params, gsl_matrix* jac) {
  const auto& d = *static_cast<FitData*>(params);
  const double c = gsl_vector_get(x, 0);
  const double n = exponent_of(x, d);
  for (std::size_t i = 0; i < d.points->size(); ++i) {
    const double g = (*d.points)[i].g_m_s2;
    const double gn = std::pow(g, n);
    gsl_matrix_set(jac, i, 0, d.factor * gn);
    if (d.free_exponent) gsl_matrix_set(jac, i, 1, c * d.factor * gn * std::log(g));
  }
  return GSL_SUCCESS;
}

struct Solved {
  bool ok = false;
  std::string status;
  double c = BeverlooFit::kNaN, c_se = BeverlooFit::kNaN;
  double n = BeverlooFit::kNaN, n_se = BeverlooFit::kNaN;
  double rms = BeverlooFit::kNaN;
};

Solved solve(const std::vector<RatePoint>& pts, double factor, bool free_exponent, double c0) {
  Solved out;
  const std::size_t np = free_exponent ? 2 : 1;
  const std::size_t nobs = pts.size();
  FitData data{&pts, factor, free_exponent};

  gsl_multifit_nlinear_fdf fdf;
  fdf.f = residuals;
  fdf.df = jacobian;
  fdf.fvv = nullptr;
  fdf.n = nobs;
  fdf.p = np;
  fdf.params = &data;
  gsl_multifit_nlinear_parameters fit_params = gsl_multifit_nlinear_default_parameters();
  std::unique_ptr<gsl_multifit_nlinear_workspace, decltype(&gsl_multifit_nlinear_free)> w(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fit_params, nobs, np),
      gsl_multifit_nlinear_free);
  std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> x0(gsl_vector_alloc(np), gsl_vector_free);
  gsl_vector_set(x0.get(), 0, c0);
  if (free_exponent) gsl_vector_set(x0.get(), 1, 0.5);
  int rc = gsl_multifit_nlinear_init(x0.get(), &fdf, w.get());
  int info = 0;
  if (rc == GSL_SUCCESS) {
    rc = gsl_multifit_nlinear_driver(200, 1e-12, 1e-12, 0.0, nullptr, nullptr, &info, w.get());
    // The driver reports GSL_EMAXITER with info GSL_ENOPROG when its first step cannot lower
    // the cost: the start is already the minimum to machine precision (e.g. the n = 1/2 fit
    // starts from its closed-form solution).
    if (rc == GSL_EMAXITER && info == GSL_ENOPROG) rc = GSL_SUCCESS;
  }
  if (rc != GSL_SUCCESS) {
    out.status = std::string("gsl_multifit_nlinear: ") + gsl_strerror(rc);
    return out;
  }
  const gsl_vector* x = gsl_multifit_nlinear_position(w.get());
  const gsl_vector* f = gsl_multifit_nlinear_residual(w.get());
  gsl_matrix* jac = gsl_multifit_nlinear_jac(w.get());
  std::unique_ptr<gsl_matrix, decltype(&gsl_matrix_free)> covar(gsl_matrix_alloc(np, np),
                                                                gsl_matrix_free);
  gsl_multifit_nlinear_covar(jac, 0.0, covar.get());
  double chi = 0.0;
  gsl_blas_ddot(f, f, &chi);  // sum of squared residuals
  out.ok = true;
  out.rms = std::sqrt(chi / static_cast<double>(nobs));
  out.c = gsl_vector_get(x, 0);
  out.n = free_exponent ? gsl_vector_get(x, 1) : 0.5;
  if (nobs > np) {
    const double s2 = chi / static_cast<double>(nobs - np);
    out.c_se = std::sqrt(s2 * gsl_matrix_get(covar.get(), 0, 0));
    if (free_exponent) out.n_se = std::sqrt(s2 * gsl_matrix_get(covar.get(), 1, 1));
  }
  return out;
}

}  // namespace

BeverlooFit fit_beverloo(const std::vector<RatePoint>& points, const BeverlooGeometry& geometry) {
  const double factor = geometry.factor();
  std::vector<RatePoint> pts;
  for (const auto& p : points) {
    if (std::isfinite(p.mass_rate_kg_s) && p.mass_rate_kg_s > 0.0 && std::isfinite(p.g_m_s2) &&
        p.g_m_s2 > 0.0) {
      pts.push_back(p);
    }
  }
  BeverlooFit fit;
  fit.points = static_cast<std::int64_t>(pts.size());
  if (pts.empty()) {
    fit.status = "no flowing runs to fit";
    return fit;
  }
  // GSL's default handler aborts the process; errors come back as return codes instead.
  gsl_error_handler_t* previous = gsl_set_error_handler_off();
  // Start C from the linear least-squares solution at n = 1/2.
  double sxy = 0.0, sxx = 0.0;
  for (const auto& p : pts) {
    const double xv = factor * std::sqrt(p.g_m_s2);
    sxy += xv * p.mass_rate_kg_s;
    sxx += xv * xv;
  }
  const Solved half = solve(pts, factor, false, sxy / sxx);
  if (half.ok) {
    fit.c_half = half.c;
    fit.c_half_se = half.c_se;
    fit.rms_residual_kg_s = half.rms;
  } else {
    fit.status = half.status;
  }
  bool distinct = false;
  for (const auto& p : pts) distinct = distinct || p.g_m_s2 != pts.front().g_m_s2;
  if (!distinct) {
    if (fit.status == "ok") fit.status = "exponent of g not fitted: only one g level";
  } else {
    const Solved free = solve(pts, factor, true, half.ok ? half.c : sxy / sxx);
    if (free.ok) {
      fit.c_free = free.c;
      fit.c_free_se = free.c_se;
      fit.g_exponent = free.n;
      fit.g_exponent_se = free.n_se;
      fit.rms_residual_kg_s = free.rms;
    } else if (fit.status == "ok") {
      fit.status = free.status;
    }
  }
  gsl_set_error_handler(previous);
  return fit;
}

}  // namespace dosekit::dem
