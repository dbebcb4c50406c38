// The paper's biaxial test (§4.1) as stages of one run on the DEM engine:
//   1. generation (radius expansion, sample.h) with reduced friction,
//   2. isotropic consolidation to 0.2 MPa with the test friction,
//   3. bonding at σw = 4 MPa, T = 1 °C between pairs in contact or with a gap
//      below t0_th = 0.05·d50, β from the Eq 6 inverse for the target S_MH,
//   4. switch of the bond properties to the test's σw (stored forces kept),
//   5. isotropic consolidation to σ3',
//   6. shearing by the platens at constant strain rate with servo lateral walls.
// Stages 1–3 are prepared once; stages 4–6 run on a copy of the prepared state,
// so one sample serves several (σw, σ3') tests.
#pragma once

#include "micro/bonded_sample.h"
#include "micro/bonding.h"
#include "micro/consolidation.h"
#include "micro/dem/sample.h"
#include "micro/dem/system.h"
#include "micro/hydrate_properties.h"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace mhbs::micro
{
  /// The shared bonded sample (BondedSampleSpec: sample, contact, damping, time
  /// step, bonding) and the test's own settings.
  struct BiaxialSpec : BondedSampleSpec
  {
    double wall_kn      = 0;    ///< wall stiffness [N/m²]; 0: contact.kn
    double strain_rate  = 1.0;  ///< axial strain rate [1/s]
    double max_strain   = 0.15; ///< final axial strain [-]
    int    curve_points = 300;  ///< points of the stress–strain curve
    double servo_gain =
        1.5; ///< stress error removed per step, relative to the wall-contact stiffness (the sample behind is softer: > 1 is stable) [-]
    double              stress_tolerance      = 0.005; ///< equilibrium: |σ/σ_target − 1| [-]
    double              ufr_tolerance         = 0.01;  ///< equilibrium: unbalanced-force ratio [-]
    std::uint64_t       max_equilibrium_steps = 400000;
    std::vector<double> snapshot_strains; ///< axial strains of the VTK snapshots
  };

  struct CurvePoint
  {
    double eps_a = 0, eps_v = 0;           ///< axial (compression +), volumetric (dilation +)
    double sxx = 0, syy = 0, s = 0, t = 0; ///< wall stresses and invariants [Pa]
    double sxx_lw = 0, syy_lw = 0;         ///< Love–Weber [Pa]
    double intact_fraction = 0, coordination = 0, ufr = 0;
  };

  struct BiaxialResult
  {
    HydrateState                  test_state;
    double                        sigma3 = 0;
    std::vector<CurvePoint>       curve;
    double                        beta = 0, S_MH = 0, e_p = 0;
    double                        peak_t = 0, axial_strain_at_peak = 0, E50 = 0, residual_t = 0;
    double                        max_dilation = 0, max_dilation_rate = 0;
    std::size_t                   bonds_formed = 0, bonds_intact_end = 0, particles = 0;
    std::array<std::size_t, 4>    breaks_by_mode{}; ///< index = BreakMode
    double                        intact_bond_fraction_end = 0;
    std::uint64_t                 steps = 0, contact_updates = 0; ///< of this test, preparation included
    double                        wall_time_s = 0, dt = 0, inertial_number = 0, ufr_mean = 0, ufr_max = 0;
    double                        sigma3_max_deviation = 0; ///< max |σxx/σ3' − 1| over the curve
    std::vector<dem::BreakRecord> breaks;
  };

  /// What the test reports while it runs: stage, its fraction done, the strain.
  using BiaxialProgress = std::function<void(const std::string &stage, double fraction, double strain)>;
  /// Called at each snapshot strain with the current state.
  using BiaxialSnapshot = std::function<void(double strain, const dem::DemSystem &)>;

  class BiaxialTest
  {
  public:
    /// Checks the specification; throws InputError naming the bad field.
    explicit BiaxialTest(BiaxialSpec spec);

    /// Stages 1–3. Throws InputError when S_MH cannot be reached (Eq 6 inverse).
    void prepare(const BiaxialProgress &progress = {});

    /// Stages 4–6 at (test σw, T, ρ) and σ3' on a copy of the prepared sample.
    BiaxialResult shear(const HydrateState &test_state, double sigma3, const BiaxialProgress &progress = {},
                        const BiaxialSnapshot &snapshot = {}) const;

    const dem::DemSystem &prepared() const { return prepared_; }
    const BiaxialSpec    &spec() const { return spec_; }
    double                beta() const { return beta_; }
    double                S_MH() const { return S_MH_; }
    double                planar_void_ratio() const { return e_p_; }
    std::uint64_t         preparation_steps() const { return prep_steps_; }
    std::uint64_t         preparation_contact_updates() const { return prep_updates_; }
    double                preparation_wall_time() const { return prep_time_; }

  private:
    BiaxialSpec    spec_;
    dem::DemSystem prepared_;
    double         beta_ = 0, S_MH_ = 0, e_p_ = 0, d50_ = 0;
    std::uint64_t  prep_steps_ = 0, prep_updates_ = 0;
    double         prep_time_ = 0;
  };

  /// Post-processing shared by the test and its checks: peak, E50 (secant of
  /// σyy − σxx at half its peak), residual t (mean over the last 10 % of strain),
  /// max dilation and max dilation rate (dε_v/dε_a over 1 % strain windows).
  void evaluate_curve(BiaxialResult &r);
} // namespace mhbs::micro
