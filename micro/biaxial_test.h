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
    double wall_kn = 0; ///< wall stiffness [N/m²]; 0: contact.kn
    /// Axial strain rate of the platens [1/s]. The default loading (0.05 s⁻¹ with
    /// pause_on_break) is the cheapest measured to give peak t and E50 within 2 % of
    /// a ten times slower run on the test sample (0.7 %), and within 1.6 % of
    /// 0.01 s⁻¹ at σ3' = 1 MPa on 500 disks (README "Rate convergence"); 1 s⁻¹
    /// without pauses (the earlier default) inflates the peak by 4–23 %.
    double strain_rate  = 0.05;
    double max_strain   = 0.15; ///< final axial strain [-]
    int    curve_points = 300;  ///< points of the stress–strain curve
    double servo_gain =
        1.5; ///< stress error removed per step, relative to the wall-contact stiffness (the sample behind is softer: > 1 is stable) [-]
    double        stress_tolerance      = 0.005; ///< equilibrium: |σ/σ_target − 1| [-]
    double        ufr_tolerance         = 0.01;  ///< equilibrium: unbalanced-force ratio [-]
    std::uint64_t max_equilibrium_steps = 400000;
    /// A consolidation stage that ends at max_equilibrium_steps short of its
    /// stress is an error (false), or accepted as it stands (true: benchmarks
    /// that need a representative packing, not the stress).
    bool                accept_unconverged_consolidation = false;
    std::vector<double> snapshot_strains; ///< axial strains of the VTK snapshots
    /// Step-level stiffness (StepResponse): the secant at this axial strain, and
    /// the initial tangent as the least-squares slope of q over this strain range
    /// (it starts after the platen start-up transient, README) [-].
    double secant_strain = 1e-3;
    double tangent_from = 3e-4, tangent_to = 6e-4;
    /// Rate indicator: steps of a hold at the peak (platens stopped, servo lateral
    /// walls on) run on a copy of the state at the peak of the curve; 0: no hold.
    std::uint64_t hold_steps = 2000;
    /// Quasi-static loading (README "Rate convergence"). With pause_on_break a
    /// bond break during the shear stops the platens (the servo lateral walls go
    /// on) until the sample has relaxed — unbalanced-force ratio below
    /// relax_ufr_tolerance, checked every relax_check_steps steps, at most
    /// max_relax_steps — so a break cascade runs at fixed strain instead of under
    /// further loading. relax_increment > 0 pauses in the same way after every
    /// such axial strain increment (strain increments with relaxation).
    bool          pause_on_break      = true;
    double        relax_ufr_tolerance = 0.01;
    std::uint64_t relax_check_steps   = 50;
    std::uint64_t max_relax_steps     = 200000;
    double        relax_increment     = 0;
    /// Adaptive rate: every relax_check_steps steps the platen rate is halved
    /// (down to min_strain_rate) when the unbalanced-force ratio exceeds
    /// adaptive_ufr, and raised by 1/4 (up to strain_rate) when it is below half
    /// of it; 0: constant rate.
    double adaptive_ufr    = 0;
    double min_strain_rate = 0.001; ///< [1/s]
  };

  struct CurvePoint
  {
    double eps_a = 0, eps_v = 0;           ///< axial (compression +), volumetric (dilation +)
    double sxx = 0, syy = 0, s = 0, t = 0; ///< wall stresses and invariants [Pa]
    double sxx_lw = 0, syy_lw = 0;         ///< Love–Weber [Pa]
    double intact_fraction = 0, coordination = 0, ufr = 0;
  };

  /// The step-level response q(ε_a) of one shear, q = σyy − σxx, fed at every
  /// step: E50 (secant from the start to the first crossing of half the peak,
  /// interpolated between the two steps that bracket it), the secant at a fixed
  /// strain and the least-squares tangent over a strain range. The peak is known
  /// only at the end, so it keeps the steps at which q reached a new maximum, each
  /// with the step before it, and drops those below half the running maximum: no
  /// final peak can have its half-crossing there. Memory: the record steps between
  /// half the running maximum and the maximum (max_stored()).
  class StepResponse
  {
  public:
    StepResponse() = default;
    /// Strains are taken relative to eps0, stresses to q0.
    StepResponse(double eps0, double q0, double secant_strain, double tangent_from, double tangent_to);
    void add(double eps, double q);

    double peak_q() const { return q_max_; }
    double strain_at_peak() const { return eps_max_ - eps0_; }
    double E50() const;                       ///< 0 while q has not risen above q0
    double secant() const { return secant_; } ///< (q(ε_s) − q0)/ε_s; 0 before ε_s
    double tangent() const;                   ///< 0 with fewer than 2 steps in range
    /// |tangent of the window's first half − of its second half| / tangent: a
    /// few % where q is linear in the window, 0.3–1 and more inside the platen
    /// start-up transient (fast or soft runs); NaN with < 2 steps in a half.
    double      tangent_spread() const;
    std::size_t stored() const { return rec_.size() - head_; }
    std::size_t max_stored() const { return max_stored_; }

  private:
    struct Record
    {
      double eps_prev, q_prev, eps, q;
    };
    double              eps0_ = 0, q0_ = 0, eps_s_ = 0, t_from_ = 0, t_to_ = 0;
    double              eps_last_ = 0, q_last_ = 0, q_max_ = 0, eps_max_ = 0, secant_ = 0;
    std::vector<Record> rec_;
    std::size_t         head_ = 0, max_stored_ = 0;
    /// Least-squares line through the points added, by Welford's online update.
    struct LineFit
    {
      double n = 0, mx = 0, my = 0, cxx = 0, cxy = 0;
      void   add(double x, double y);
      double slope() const { return n >= 2 && cxx > 0 ? cxy / cxx : 0.0; }
    };
    LineFit fit_, first_half_, second_half_; // the tangent window, and its halves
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
    std::uint64_t                 shear_rebuilds = 0;             ///< Verlet-list rebuilds of the σw switch and shear
    double                        wall_time_s = 0, dt = 0, inertial_number = 0, ufr_mean = 0, ufr_max = 0;
    double                        sigma3_max_deviation = 0; ///< max |σxx/σ3' − 1| over the curve
    std::vector<dem::BreakRecord> breaks;
    /// Step-level (StepResponse): E50, secant at spec.secant_strain, initial
    /// tangent; the peak of q/2 at step level and its strain (≥ the curve's).
    double      E50_curve = 0; ///< E50 from the curve points (depends on curve_points)
    double      E_secant = 0, E_tangent = 0, peak_t_step = 0, axial_strain_at_peak_step = 0;
    double      E_tangent_spread = 0; ///< StepResponse::tangent_spread(): > 0.2 flags a non-linear window
    std::size_t step_record_max  = 0; ///< most records StepResponse held at once
    /// Bonds broken by the σw switch and the isotropic consolidation to σ3'
    /// (before shearing), over bonds_formed.
    double consolidation_broken_fraction = 0;
    /// Rate indicators at the curve's peak: kinetic over stored elastic energy,
    /// and the hold (spec.hold_steps with the platens stopped, on a copy): the
    /// relative drop of t and the bonds it breaks (over bonds_formed).
    double kinetic_energy_fraction_peak = 0, hold_t_drop = 0, hold_broken_fraction = 0;
    /// Cost of the shear: steps with the platens moving, steps of the pauses
    /// (pause_on_break, relax_increment), pauses, and pauses that ended at
    /// max_relax_steps without reaching relax_ufr_tolerance.
    std::uint64_t loading_steps = 0, relax_steps = 0, pauses = 0, unrelaxed_pauses = 0;
    double        mean_strain_rate = 0; ///< axial strain over the shear's time, pauses included [1/s]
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
    /// Servo walls to the isotropic p; throws InputError if not within max_equilibrium_steps.
    void consolidate_walls(dem::DemSystem &sys, double p, const char *stage, const BiaxialProgress &progress) const;

    BiaxialSpec    spec_;
    dem::DemSystem prepared_;
    double         beta_ = 0, S_MH_ = 0, e_p_ = 0, d50_ = 0;
    std::uint64_t  prep_steps_ = 0, prep_updates_ = 0;
    double         prep_time_ = 0;
  };

  /// Post-processing shared by the test and its checks: peak, E50_curve (secant of
  /// σyy − σxx at half its peak, from the curve points), residual t (mean over the last 10 % of strain),
  /// max dilation and max dilation rate (dε_v/dε_a over 1 % strain windows).
  void evaluate_curve(BiaxialResult &r);
} // namespace mhbs::micro
