// The paper's macroscopic laws for hydrate-bearing sand (Eqs 8, 10a, 10b, 12, 14, 16):
// secant modulus E50, apparent cohesion c and friction angle φ as functions of the
// state. The constants are a preset (the paper's) or come from a fit (fit/).
#pragma once

#include "micro/hydrate_properties.h"

#include <string>
#include <utility>
#include <vector>

namespace mhbs::fit
{
  /// State of a sample or a Gauss point, as the laws see it.
  struct MacroState
  {
    micro::HydrateState hydrate;      ///< σw [Pa], T [°C], ρ [kg/m³]
    double              S_MH   = 0.4; ///< hydrate saturation [-]
    double              sigma3 = 1e6; ///< effective confining pressure σ3' [Pa]
  };

  /// Constants of every law, defaulting to the values printed in the paper.
  struct MacroLawConstants
  {
    double S_MH0 = 0.20;
    // Eq 8: E50/pa = A1 σ3'/pa + (A2 σw/pa + A3)(S − S0)^A4
    double A1 = 6.46, A2 = 1.36, A3 = 1470.0, A4 = 0.30;
    // Eq 10a: c/pa = (B1 σw/pa + B2)(S − S0)^B3
    double B1 = 0.115, B2 = -0.10, B3 = 0.43;
    // Eq 10b: φ = C0 − C1 (σw/pa)^C2. C1 = +0.14: the printed −0.14 would make φ
    // rise with σw, against the text and Fig 16.
    double C0 = 23.2, C1 = 0.14, C2 = 0.72;
    // Eq 12: E50 = a1 σ3' + a2 E_MH (S − S0)^a3
    double a1 = 6.92, a2 = 0.55, a3 = 0.30;
    // Eq 14: c = b1 σtMH (S − S0)^b2
    double b1 = 0.20, b2 = 0.42;
    // Eq 16: φ = φ_host − c1 (σtMH/pa)^c2  (σ_MH of Eq 16 is σtMH, as the text says)
    double phi_host = 23.8, c1 = 0.21, c2 = 0.77;
    // Not the paper's: E50 with a bond-survival transition (README "Campaign and
    // fits"). E50 = t0 + t1 σ3' + t2 E_MH (S − S0)^t3 / (1 + (σ3'/σ*)^t6),
    // σ* = t4 σtMH (S − S0)^t5: the bonded modulus while the bonds survive the
    // confinement, the sand's t0 + t1 σ3' once σ3' exceeds a fraction of the bond
    // strength. Fitted: t0, t2–t5 (start values; t0 = 0 is the earlier form);
    // given: t1 (a free t1 fits the DEM data with a sand modulus falling with σ3')
    // and the sharpness t6.
    double t0 = 0.0, t1 = 0.0, t2 = 12.0, t3 = 0.0, t4 = 0.5, t5 = 0.3, t6 = 10.0;
    // Not the paper's: φ falling with the saturation too (README "Campaign and
    // fits"). φ = f0 − f1 (S − S0) − f2 σtMH/pa, linear in its constants (the
    // power forms of Eqs 10b/16 degenerate on the DEM data: exponents → 0);
    // φ → f0, the host sand's angle, as S → S0 and σtMH → 0.
    double f0 = 24.0, f1 = 10.0, f2 = 0.05;
    // Not the paper's: φ decaying from the host sand's angle as the bonds grow
    // (README "Campaign and fits"). φ = h0 + (h4 − h0) exp(−X/h1),
    // X = max(0, σtMH/pa − h2)(S − S0)^h3: the host's h4 (given: the host sand's
    // secant angle, 24.5° measured) while the bonds are below a strength h2, the
    // strongly bonded floor h0 at large X. The seven-seed campaign's φ means lie on
    // one curve of the c law's variable, which the linear law misses (p 0.05).
    double h0 = 15.0, h1 = 5.0, h2 = 20.0, h3 = 1.0, h4 = 24.5;
    // Not the paper's: c linear in σtMH with an intercept (README "Campaign and
    // fits"). c = pa (g1 σtMH/pa + g2 + g4 (S − S0))(S − S0)^g3: Eq 10a's form
    // with σtMH for σw, so that it carries T and ρ as Eq 14 does (Eq 14, c ∝ σtMH,
    // misses the DEM's state means beyond their seed scatter); g4 lets the
    // strength at which c vanishes fall with the saturation (g4 = 0: the
    // three-constant form, rejected by the seven-seed campaign, p 0.002).
    double g1 = 0.3, g2 = 0.0, g3 = 0.5, g4 = 0.0;
    // The laws the surrogate uses (keys of laws(), one per quantity): the paper's
    // Eqs 12, 14, 16 unless a preset or a fitted surrogate.prm names others.
    std::string E50_law = "eq12", c_law = "eq14", phi_law = "eq16";
  };

  /// A named set of constants: `laws/preset` in every command that uses the laws.
  struct LawPreset
  {
    const char       *name;
    const char       *description; ///< where the constants come from (one line)
    MacroLawConstants constants;
  };
  /// "paper" (the defaults of MacroLawConstants) first, then the DEM campaign's fit.
  const std::vector<LawPreset> &law_presets();

  /// The three surrogate parameters.
  struct MohrCoulombParameters
  {
    double E50 = 0; ///< [Pa]
    double c   = 0; ///< [Pa]
    double phi = 0; ///< [degrees]
  };

  double E50_eq8(const MacroState &s, const MacroLawConstants &k = {});
  double cohesion_eq10a(const MacroState &s, const MacroLawConstants &k = {});
  double friction_angle_eq10b(const MacroState &s, const MacroLawConstants &k = {});
  double E50_eq12(const MacroState &s, const MacroLawConstants &k = {});
  double cohesion_eq14(const MacroState &s, const MacroLawConstants &k = {});
  double friction_angle_eq16(const MacroState &s, const MacroLawConstants &k = {});
  double E50_transition(const MacroState &s, const MacroLawConstants &k = {});
  double friction_angle_linear(const MacroState &s, const MacroLawConstants &k = {});
  double cohesion_linear(const MacroState &s, const MacroLawConstants &k = {});
  double friction_angle_decay(const MacroState &s, const MacroLawConstants &k = {});

  /// A constant of the laws: its name (laws/<name>), the member of
  /// MacroLawConstants, and its doc (the parameter's description).
  struct LawConstant
  {
    const char *name;
    double MacroLawConstants::*member;
    const char                *doc;
  };
  /// Every constant of MacroLawConstants, once: S_MH0, then each law's in the laws() order.
  const std::vector<LawConstant> &law_constants();

  /// One law as a table row: the fits choose its free constants from it, the
  /// checks name them.
  struct Law
  {
    const char *key;      ///< "eq8", "eq10a", ... (summary keys)
    const char *equation; ///< "Eq 8", ... (messages)
    const char *quantity; ///< "E50" [Pa], "c" [Pa] or "phi" [deg]
    double (*value)(const MacroState &, const MacroLawConstants &);
    std::vector<std::pair<const char *, double MacroLawConstants::*>> constants; ///< fitted
    bool                                                              paper = true;
    /// Constants of the form that a fit takes as given (written beside the fitted
    /// ones, so that a fitted surrogate.prm means what the fit meant).
    std::vector<std::pair<const char *, double MacroLawConstants::*>> given = {};
  };

  /// Eqs 8, 10a, 10b, 12, 14, 16, in that order, then the forms that are not the
  /// paper's (`paper` false), fitted beside them.
  const std::vector<Law> &laws();
  const Law              &law(const std::string &key);

  /// The law at `s`, checked: finite and in range (E50 > 0, c >= 0, 0 < φ < 90°),
  /// else InputError naming the law and its constants (laws/a1, ...).
  double checked_law(const Law &law, const MacroState &s, const MacroLawConstants &k);

  /// k.E50_law, k.c_law, k.phi_law (by default Eqs 12, 14, 16, the general T-,
  /// ρ-dependent forms) after checking the state (hydrate stable, S_MH > S_MH0,
  /// σ3' ≥ 0) and the results (checked_law). Throws InputError otherwise.
  MohrCoulombParameters surrogate_parameters(const MacroState &s, const MacroLawConstants &k = {});
} // namespace mhbs::fit
