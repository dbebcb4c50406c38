// The hydrate bond contact law (paper Eqs 1–4): stiffness, strength envelope,
// and the per-step state update the DEM engine calls for every bonded pair.
#pragma once

#include "micro/bond_geometry.h"
#include "micro/hydrate_properties.h"

#include <cstdint>

namespace mhbs::micro
{
  /// Stiffness and strength of one bond: everything the update needs.
  struct BondParameters
  {
    double kn    = 0; ///< normal stiffness Kn = B E_MH / t [N/m²] (per unit thickness)
    double ks    = 0; ///< shear stiffness Ks = 2/3 Kn
    double kr    = 0; ///< rolling stiffness Kr = Kn B²/12 [N]
    double R_tb  = 0; ///< tensile strength B σtMH [N/m]
    double R_cb  = 0; ///< compressive strength B σcMH [N/m]
    double width = 0; ///< B [m], the lever arm that turns Eq 4b into a moment
  };

  /// Eq 2 and Eq 4c–d from the bond geometry and the hydrate properties;
  /// `stiffness_factor` multiplies the Eq 2 stiffnesses Kn, Ks, Kr (a calibration
  /// knob, README; 1: the paper as printed), never the strengths.
  BondParameters bond_parameters(const BondGeometry &g, const HydrateProperties &h, double stiffness_factor = 1.0);

  /// Shear strength without moment, Eq 4a: 1.38·0.38·(Fn+Rtb)·ln((Rcb+Rtb)/(Fn+Rtb))^0.59.
  /// Zero outside −Rtb < Fn < Rcb.
  double shear_strength(double Fn, double R_tb, double R_cb);

  /// Rolling strength without shear, B × Eq 4b (Eq 4b as printed is a force).
  double rolling_strength(double Fn, double R_tb, double R_cb, double width);

  enum class BreakMode : std::uint8_t
  {
    none        = 0,
    tension     = 1, ///< Fn ≤ −Rtb
    compression = 2, ///< Fn ≥ Rcb
    shear       = 3  ///< M²/Rrb0² + Fs²/Rsb0² ≥ 1 (Eq 3)
  };

  const char *to_string(BreakMode m);

  /// Eqs 3–4: which limit, if any, the forces (Fn, Fs, M) reach.
  BreakMode breakage_test(const BondParameters &p, double Fn, double Fs, double M);

  /// A sufficient condition for (Fn, Fs, M) inside Eq 3 without pow/log or a
  /// division (true only where breakage_test() says none; false may be either).
  /// The ellipse (Fs/Rs)² + (M/Rr)² < 1 with Rs = a·S, Rr = B·c·S (S the Eq 4
  /// shape, a = 1.38·0.38, c = 1.366·0.741) is (M a)² + (Fs B c)² < (S a B c)².
  /// With x = Fn + Rtb, K = Rcb + Rtb, u = x/K ∈ (0, 1): ln(1/u)^0.59 / (1 − u)
  /// has one minimum, 1.5818 at u = 0.3767, so S = x ln(K/x)^0.59 ≥ 1.58 x (K − x)/K;
  /// 1.56 leaves 1.4 % for round-off. Both sides times K². The engine calls this
  /// for every intact bond at every step; ≥ 1.4 % inside the ellipse decides here.
  inline bool far_inside_envelope(const BondParameters &p, double Fn, double Fs, double M)
  {
    const double x = Fn + p.R_tb, K = p.R_cb + p.R_tb;
    if (!(x > 0) || !(Fn < p.R_cb))
      return false;
    constexpr double a = 1.38 * 0.38, c = 1.366 * 0.741;
    const double     Ma = M * a, Fb = Fs * (p.width * c), S = 1.56 * x * (K - x) * a * (p.width * c);
    return (Ma * Ma + Fb * Fb) * (K * K) < S * S;
  }

  /// History of one bond. Forces are stored and updated incrementally, so that a
  /// change of stiffness (σw switch) keeps the stored forces; at constant Kn the
  /// normal update Fn += Kn Δun is exactly Eq 1a, Fn = Kn (un − u0).
  struct BondState
  {
    double Fn     = 0; ///< normal force, compression positive [N/m]
    double Fs     = 0; ///< shear force [N/m]
    double M      = 0; ///< moment [N]
    bool   intact = true;
  };

  /// Applies the relative displacement increments (Δun overlap increment,
  /// Δus tangential, Δθ relative rotation) to an intact bond: Eq 1, then Eq 3–4.
  /// On breakage the forces vanish (brittle) and the mode is returned. Inline:
  /// most bonds are far inside their envelope, decided without a call.
  inline BreakMode update_bond(const BondParameters &p, BondState &s, double d_un, double d_us, double d_theta)
  {
    if (!s.intact)
      return BreakMode::none;
    s.Fn += p.kn * d_un;
    s.Fs += p.ks * d_us;
    s.M += p.kr * d_theta;
    if (far_inside_envelope(p, s.Fn, s.Fs, s.M))
      return BreakMode::none;
    const BreakMode mode = breakage_test(p, s.Fn, s.Fs, s.M);
    if (mode != BreakMode::none)
      {
        s.intact = false;
        s.Fn = s.Fs = s.M = 0.0;
      }
    return mode;
  }
} // namespace mhbs::micro
