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
  /// On breakage the forces vanish (brittle) and the mode is returned.
  BreakMode update_bond(const BondParameters &p, BondState &s, double d_un, double d_us, double d_theta);
} // namespace mhbs::micro
