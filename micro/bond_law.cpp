#include "micro/bond_law.h"

#include <cmath>

namespace mhbs::micro
{
  BondParameters bond_parameters(const BondGeometry &g, const HydrateProperties &h, double stiffness_factor)
  {
    BondParameters p;
    p.width = g.width;
    p.kn    = g.width * h.E / g.thickness * stiffness_factor;
    p.ks    = 2.0 / 3.0 * p.kn;
    p.kr    = p.kn * g.width * g.width / 12.0;
    p.R_tb  = g.width * h.sigma_t;
    p.R_cb  = g.width * h.sigma_c;
    return p;
  }

  namespace
  {
    // (Fn+Rtb)·ln((Rcb+Rtb)/(Fn+Rtb))^0.59, the shape shared by Eq 4a and 4b.
    double envelope_shape(double Fn, double R_tb, double R_cb)
    {
      const double x = Fn + R_tb;
      if (!(x > 0) || !(Fn < R_cb))
        return 0.0;
      return x * std::pow(std::log((R_cb + R_tb) / x), 0.59);
    }
  } // namespace

  double shear_strength(double Fn, double R_tb, double R_cb) { return 1.38 * 0.38 * envelope_shape(Fn, R_tb, R_cb); }

  double rolling_strength(double Fn, double R_tb, double R_cb, double width)
  {
    return width * 1.366 * 0.741 * envelope_shape(Fn, R_tb, R_cb);
  }

  const char *to_string(BreakMode m)
  {
    switch (m)
      {
        case BreakMode::none:
          return "none";
        case BreakMode::tension:
          return "tension";
        case BreakMode::compression:
          return "compression";
        case BreakMode::shear:
          return "shear";
      }
    return "?";
  }

  BreakMode breakage_test(const BondParameters &p, double Fn, double Fs, double M)
  {
    if (Fn <= -p.R_tb)
      return BreakMode::tension;
    if (Fn >= p.R_cb)
      return BreakMode::compression;
    // Fast path, exact in its verdict (far_inside_envelope()): no pow/log.
    if (far_inside_envelope(p, Fn, Fs, M))
      return BreakMode::none;
    // Eq 3 with the Eq 4 shape S (Rs = 1.38·0.38·S, Rr = B·1.366·0.741·S; pow/log
    // once, the same values bit for bit as shear_strength() and rolling_strength()),
    // (Fs/Rs)² + (M/Rr)² < 1 multiplied out so that S → 0 at the tips stays finite.
    const double S = envelope_shape(Fn, p.R_tb, p.R_cb), rs = 1.38 * 0.38 * S, rr = p.width * 1.366 * 0.741 * S;
    const double lhs = M * M * rs * rs + Fs * Fs * rr * rr, rhs = rs * rs * rr * rr;
    return lhs >= rhs ? BreakMode::shear : BreakMode::none;
  }

} // namespace mhbs::micro
