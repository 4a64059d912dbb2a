// Cohesion laws added to the normal force of a contact (ContactModel composes them with the
// normal and tangential models). `overlap` is r_i + r_j - |x_i - x_j| (grain-grain) or
// r_i - (distance to the wall) (grain-wall, r_j = 0); a negative overlap is a gap s = -overlap.
//
// SJKR, simplified JKR as LIGGGHTS' `cohesion sjkr` (src/cohesion_model_sjkr.h): while in
// contact, an attraction F = k_c A, k_c the cohesion energy density (J/m^3), A the area of the
// circle where the undeformed spheres intersect:
//   grain-grain  A = pi/4 d (2 r_i - d)(2 r_j - d)(2 r_i + 2 r_j - d) / r^2, r = r_i + r_j - d
//                (LIGGGHTS' -pi/4 (r-ri-rj)(r+ri-rj)(r-ri+rj)(r+ri+rj)/r^2, written in d)
//   grain-wall   A = pi d (2 r_i - d)  (LIGGGHTS' (ri^2 - r^2) pi, r = r_i - d)
// No range: zero at and beyond first touch.
//
// Van der Waals, Hamaker's sphere-sphere force in Derjaguin's approximation (Israelachvili,
// Intermolecular and Surface Forces, 3rd ed. 2011, table 13.1): F = A_H R* / (6 s^2), R* =
// r_i r_j / (r_i + r_j) (r_i for a wall), s the surface gap, held at F(s_min) for s < s_min
// (in contact too: the surfaces cannot come closer than s_min) and zero from s >= s_cut. The
// force acts before contact, over the range s_cut, and has no hysteresis.
//
// Neither law changes the Coulomb limit: the tangential model sees the normal model's force
// (elastic + dashpot), which includes the compression the adhesion itself causes. This is
// LIGGGHTS' default (`tangential_reduce off`: cohesion_model_sjkr.h adds F to sidata.Fn only
// when tangential_reduce is on; tangential_model_history.h caps at xmu * fabs(sidata.Fn)).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace dosekit::dem {

enum class CohesionLaw : std::uint8_t {
  none,  ///< no cohesion
  sjkr,  ///< simplified JKR: cohesion energy density times contact area, in contact only
  vdw,   ///< van der Waals (Hamaker), with a minimum separation and a cut-off
};

struct Cohesion {
  CohesionLaw law = CohesionLaw::none;
  double energy_density_j_m3 = 0.0;   ///< SJKR: k_c (J/m^3)
  double hamaker_j = 0.0;             ///< vdW: Hamaker constant A_H (J)
  double min_separation_m = 4.0e-10;  ///< vdW: s_min, the force is held at F(s_min) below it (m)
  double cutoff_m = 0.0;              ///< vdW: s_cut, no force at gaps s >= s_cut (m)

  /// How far beyond contact the law reaches (m): the contact test and the neighbour lists use
  /// r_i + r_j + range.
  [[nodiscard]] double range_m() const { return law == CohesionLaw::vdw ? cutoff_m : 0.0; }

  /// The attraction (N, >= 0) at `overlap_m` (negative: a gap) between radii r_i and r_j
  /// (r_j = 0: a wall), R* = r_eff.
  [[nodiscard]] double force_n(double overlap_m, double r_i, double r_j, double r_eff) const {
    switch (law) {
      case CohesionLaw::none:
        return 0.0;
      case CohesionLaw::sjkr: {
        if (overlap_m <= 0.0) return 0.0;
        const double d = overlap_m;
        double area = 0.0;
        if (r_j == 0.0) {
          area = std::numbers::pi * d * (2.0 * r_i - d);
        } else {
          const double r = r_i + r_j - d;
          area = std::numbers::pi / 4.0 * d * (2.0 * r_i - d) * (2.0 * r_j - d) *
                 (2.0 * (r_i + r_j) - d) / (r * r);
        }
        return area > 0.0 ? energy_density_j_m3 * area : 0.0;
      }
      case CohesionLaw::vdw: {
        const double s = -overlap_m;
        if (s >= cutoff_m) return 0.0;
        const double s_eff = s < min_separation_m ? min_separation_m : s;
        return hamaker_j * r_eff / (6.0 * s_eff * s_eff);
      }
    }
    return 0.0;
  }
};

}  // namespace dosekit::dem
