// One bonded-sample preparation for both engines (issue 8): the biaxial test
// (walls) and the periodic RVE (cell) share the specification and the stages
//   1. generation by radius expansion with the reduced friction mu_generation,
//   2. consolidation to sigma_consolidation, then the test friction and again,
//   3. bonding at bond_state (β from the Eq 6 inverse for the target S_MH).
// Only the boundary differs: the caller passes its consolidation (servo walls
// or servo cell); generation, the time step and the sample area come from the
// engine's own boundary policy.
#pragma once

#include "micro/bonding.h"
#include "micro/dem/contact_law.h"
#include "micro/dem/sample.h"
#include "micro/dem/system.h"
#include "micro/hydrate_properties.h"

#include <cstdint>
#include <functional>
#include <string>

namespace mhbs::micro
{
  struct BondedSampleSpec
  {
    dem::SampleSpec sample;
    dem::ContactLaw contact;                  ///< host-sand contact (calibrated defaults: README)
    double          mu_generation      = 0.1; ///< friction during generation (sets the density)
    double          damping            = 0.7; ///< PFC local damping coefficient [-]
    double          dt_safety          = 0.5; ///< time step = safety × √(m/k)_min
    double          density_scaling    = 1;   ///< mass scaling factor for quasi-static runs [-]
    int             threads            = 1;
    long            parallel_min_items = 8192; ///< see ThreadSchedule::parallel_min_items

    bool         bonded   = true;
    double       S_MH     = 0.4;              ///< target hydrate saturation [-]
    double       S_MH0    = 0.2;              ///< Eq 6 threshold [-]
    double       t0_ratio = 0.05;             ///< t0_th / d50 [-]
    HydrateState bond_state{4e6, 1.0, 900.0}; ///< hydrate state at bonding
    /// Multiplies the Eq 2 bond stiffnesses (Kn, Ks, Kr), not the strengths:
    /// 1 is the paper as printed (README: calibration against the paper) [-].
    double bond_stiffness_factor = 1.0;

    double sigma_consolidation = 0.2e6; ///< effective pressure of bonding [Pa]
  };

  /// The parameter names of the shared fields as a command spells them.
  struct BondedSampleNames
  {
    const char *particles, *kn, *ks, *sigma_consolidation;
  };
  inline constexpr BondedSampleNames biaxial_names{"sample/particles", "contact/kn", "contact/ks",
                                                   "test/sigma_consolidation"};
  inline constexpr BondedSampleNames rve_names{"rve/particles", "rve/kn", "rve/ks", "rve/sigma_consolidation"};

  /// What the engine resolves. Grain stiffness: below 1e7 N/m² grains of a
  /// loaded sand overlap by tens of per cent; above 1e11 the time step (∝ 1/√kn)
  /// makes a preparation take over ten times the default's 1e9 steps count.
  /// Stress (mean contact overlap ≈ σ/kn of a diameter): at most 5 % overlap,
  /// and at least 1e-6 kn, below which the servo's settling (velocity ∝ √σ)
  /// needs more steps than a stage's bound.
  inline constexpr double min_grain_stiffness = 1e7, max_grain_stiffness = 1e11;
  inline constexpr double max_stress_per_kn = 0.05, min_stress_per_kn = 1e-6;

  /// Throws InputError naming `parameter` unless min_stress_per_kn·kn <= σ <=
  /// max_stress_per_kn·kn (`kn_name` names the grain stiffness in the message).
  void check_resolvable_stress(double sigma, double kn, const char *parameter, const char *kn_name);

  /// Checks the shared fields (throws InputError naming the parameter as
  /// `names` spells it); `copies` is the number of samples held at once (memory check).
  void check_bonded_sample_spec(const BondedSampleSpec &spec, int copies,
                                const BondedSampleNames &names = biaxial_names);

  struct PreparedSample
  {
    double beta = 0, S_MH = 0, e_p = 0, d50 = 0;
  };

  /// Stage progress: stage name and the fraction done.
  using PreparationProgress = std::function<void(const std::string &stage, double fraction)>;

  /// Stages 1–3 on `sys` (its boundary already set up, e.g. the wall stiffness):
  /// `consolidate(p, stage)` brings the sample to the isotropic effective stress p
  /// (and throws InputError if it cannot within its bound of steps).
  template <class Sys>
  PreparedSample prepare_bonded_sample(Sys &sys, const BondedSampleSpec &spec,
                                       const std::function<void(double, const char *)> &consolidate,
                                       const PreparationProgress                       &progress = {});
} // namespace mhbs::micro
