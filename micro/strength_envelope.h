// The peak strength line of a set of biaxial tests: t = s sin φ + c cos φ in the
// (s, t) plane, s = (σ1 + σ3)/2, t = (σ1 − σ3)/2 at the peaks (the Mohr–Coulomb
// envelope of plane strain), by least squares over the tests.
#pragma once

#include <vector>

namespace mhbs::micro
{
  struct StrengthLine
  {
    double phi_deg = 0; ///< friction angle [deg]
    double c       = 0; ///< cohesion [Pa]
  };

  /// `s`, `t`: the peaks [Pa], at least two distinct s (InputError otherwise).
  StrengthLine fit_strength_line(const std::vector<double> &s, const std::vector<double> &t);

  /// The secant (cohesionless) convention of a sand's friction angle: the line
  /// t = s sin φ through the origin, by least squares (sin φ = Σ s t / Σ s²) [deg].
  /// One peak gives its own secant angle asin(t/s). InputError without a peak at s > 0.
  double fit_secant_angle(const std::vector<double> &s, const std::vector<double> &t);
} // namespace mhbs::micro
