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
    // Inside the Eq 3 ellipse of an envelope shape S (Rs = 1.38·0.38·S, Rr =
    // B·1.366·0.741·S), written without division so that S → 0 at the envelope's
    // tips stays finite.
    // The two sides of (Fs/Rs)² + (M/Rr)² < 1, multiplied out.
    const auto sides = [&](double S, double &lhs, double &rhs) {
      const double rs = 1.38 * 0.38 * S, rr = p.width * 1.366 * 0.741 * S;
      lhs = M * M * rs * rs + Fs * Fs * rr * rr, rhs = rs * rs * rr * rr;
    };
    const auto inside = [&](double S) {
      double lhs, rhs;
      sides(S, lhs, rhs);
      return lhs < rhs;
    };
    // Fast path, exact in its verdict: with x = Fn + Rtb, K = Rcb + Rtb and
    // L = ln(K/x) ≥ 1 − x/K, L^0.59 ≥ min(1, L) ≥ (K − x)/K, so the envelope shape
    // is at least x(K − x)/K. A point inside the ellipse built on that lower bound
    // (with 1 % margin for round-off) is inside Eq 3: no pow/log needed. The DEM
    // engine calls this for every intact bond at every step, mostly far inside.
    const double x = Fn + p.R_tb, K = p.R_cb + p.R_tb; // 0 < x < K here
    if (inside(0.99 * x * (K - x) / K))
      return BreakMode::none;
    // Second tier, for bonds the first one cannot clear (loaded near their
    // strength): with y = K/x > 1, L = ln y ≥ 2(y − 1)/(y + 1) =: ℓ, and
    // L^0.59 ≥ ℓ^0.59 ≥ √ℓ for ℓ ≥ 1, ≥ ℓ for ℓ < 1 — tighter than the bound
    // above (at Fn = 0 it is 21 % below the envelope instead of 45 %), still
    // only square roots.
    const double y = K / x, l = 2 * (y - 1) / (y + 1);
    if (inside(0.99 * x * (l >= 1 ? std::sqrt(l) : l)))
      return BreakMode::none;
    // Eq 4a and B × Eq 4b share their shape: evaluate pow/log once (the DEM
    // engine calls this for every intact bond at every step). Same values, bit
    // for bit, as shear_strength() and rolling_strength().
    double lhs, rhs;
    sides(envelope_shape(Fn, p.R_tb, p.R_cb), lhs, rhs);
    return lhs >= rhs ? BreakMode::shear : BreakMode::none;
  }

  BreakMode update_bond(const BondParameters &p, BondState &s, double d_un, double d_us, double d_theta)
  {
    if (!s.intact)
      return BreakMode::none;
    s.Fn += p.kn * d_un;
    s.Fs += p.ks * d_us;
    s.M += p.kr * d_theta;
    const BreakMode mode = breakage_test(p, s.Fn, s.Fs, s.M);
    if (mode != BreakMode::none)
      {
        s.intact = false;
        s.Fn = s.Fs = s.M = 0.0;
      }
    return mode;
  }
} // namespace mhbs::micro
