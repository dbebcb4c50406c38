// The periodic, deforming bonded RVE as a material point (SPEC §6): a bonded
// sample in a periodic cell (dem::PeriodicCell) that takes a homogeneous strain
// increment through the cell's velocity gradient, relaxes to equilibrium and
// returns the homogenised Love–Weber stress. Compression positive (SPEC §4),
// like the rest of micro/: Δε > 0 shortens, σ > 0 compresses.
//
// Preparation is the biaxial test's (prepare_bonded_sample, bonded_sample.h) on the periodic engine,
// in one of two formations (Formation): in situ (the default), the host sand is
// consolidated by the stress-controlled cell to the material point's effective
// stress and the bonds form there at its hydrate state; laboratory (the paper's
// sequence), it is bonded at the bonding pressure and σw = 4 MPa (β from the
// Eq 6 inverse for the target S_MH), switched to the test state and consolidated to σ'.
//
// The state is one PeriodicSystem (plain vectors): save()/restore() copy it;
// write()/read() put it in an HDF5 file and a read state continues bitwise.
#pragma once

#include "micro/bonded_sample.h"
#include "micro/consolidation.h"
#include "micro/dem/system.h"
#include "micro/flat_state.h"
#include "micro/hdf5_file.h"
#include "micro/static_increment.h"

#include <Eigen/Dense>

#include <cstdint>
#include <string>

namespace mhbs::micro
{
  /// When the relaxation after the loading of an increment stops.
  enum class RelaxRule
  {
    unbalanced_force, ///< unbalanced-force ratio below ufr_tolerance
    stress_change     ///< stress moved less than stress_change_tolerance over relax_check_steps
  };

  /// How a strain increment is solved. explicit_dem: loading at the cell's
  /// strain rate and damped relaxation (the reference method); static_equilibrium:
  /// the equilibrium of the affinely deformed packing by Newton
  /// (static_increment.h), handing over to explicit_dem from the start of the
  /// increment when a bond would break or Newton does not settle.
  enum class IncrementSolver
  {
    explicit_dem,
    static_equilibrium
  };

  /// How the RVE's hydrate bonds were formed, a choice the paper leaves open for
  /// the field. laboratory: the paper's biaxial-test sequence (bonded at
  /// base.sigma_consolidation and base.bond_state, switched to test_state, then
  /// consolidated to σ'), which breaks most bonds on the way to a field stress
  /// of several MPa. in_situ: natural hydrate, formed over geological time under
  /// load: the host sand is consolidated to σ' (the full in-plane tensor) and the
  /// bonds form there at test_state, stress-free.
  enum class Formation
  {
    in_situ,
    laboratory
  };

  struct RveSpec
  {
    /// Sample, contact law, damping, time step, bonding (S_MH, σw = 4 MPa state,
    /// t0 ratio) and the bonding pressure sigma_consolidation, as in the biaxial
    /// test. The defaults below make it a small square RVE. The increment
    /// settings (strain_rate, relax_rule, stress_change_tolerance, pause_on_break)
    /// are chosen from bench/rve_accuracy (README: "The RVE: accuracy against cost").
    BondedSampleSpec base = default_base();
    HydrateState     test_state{4e6, 1.0, 900.0}; ///< σw switch to this state after bonding
    Formation        formation        = Formation::in_situ;
    double           sigma            = 1e6;   ///< isotropic effective stress of the material point [Pa]
    double           strain_rate      = 0.3;   ///< cell strain rate of an increment [1/s]
    double           servo_gain       = 0.5;   ///< stress error removed per step, relative to the affine stiffness [-]
    double           servo_max_rate   = 5;     ///< cap on the consolidation strain rate [1/s]
    double           stress_tolerance = 0.002; ///< consolidation and mixed control: |σ/σ' − 1| [-]
    double           ufr_tolerance    = 2e-4;  ///< equilibrium: unbalanced-force ratio [-]
    std::uint64_t    max_relax_steps  = 200000;
    double           probe_strain     = 1e-4; ///< tangent probe size (Mandel component) [-]
    /// The stress accuracy this RVE promises as a fraction of σ' (its noise floor
    /// after relaxation) [-]: an FE² Newton stops at this floor.
    double stress_accuracy = 2e-3;
    /// Relaxation after the loading of an increment (see RelaxRule). The stress
    /// rule stops when ‖σ(n) − σ(n − relax_check_steps)‖ < stress_change_tolerance
    /// × max(‖σ − σ_start‖, 0.01 p_start): the stress still to come is a small
    /// fraction of the increment's change (p_start: mean stress at the start).
    RelaxRule     relax_rule              = RelaxRule::stress_change;
    double        stress_change_tolerance = 0.01; ///< [-]
    std::uint64_t relax_check_steps       = 50;   ///< steps between two checks of the relaxation rule
    /// A bond break during the loading suspends it (L = 0) and relaxes by the same
    /// rule before the rest of the increment: a break cascade then runs at fixed
    /// strain, as in the quasi-static limit, instead of under further loading.
    bool   pause_on_break        = true;
    double prepare_ufr_tolerance = 1e-6; ///< unbalanced-force ratio that ends prepare() [-]
    /// apply_strain_increment() (and the tangent's probes); mixed increments and
    /// the preparation are always explicit.
    IncrementSolver increment_solver = IncrementSolver::explicit_dem;

    static BondedSampleSpec default_base()
    {
      BondedSampleSpec b;
      b.sample.particles    = 300;
      b.sample.aspect       = 1.0;
      b.density_scaling     = 1.0;
      b.sigma_consolidation = 0.2e6;
      return b;
    }
  };

  /// Cost of the last apply_strain_increment() (or of prepare()).
  struct RveIncrementStats
  {
    std::uint64_t loading_steps = 0, relax_steps = 0, contact_updates = 0, rebuilds = 0;
    std::uint64_t pauses          = 0; ///< loading suspended by a bond break (pause_on_break)
    std::size_t   breaks          = 0; ///< bonds broken in the increment
    double        inertial_number = 0; ///< I = ε̇ d50 √(ρ/p) of the loading
    double        ufr             = 0; ///< unbalanced-force ratio at the end
    bool          converged       = false;
    /// increment_solver = static_equilibrium: whether Newton answered (else the
    /// explicit DEM did, from the start of the increment), why not, and its work.
    bool           solved_static     = false;
    StaticFallback fallback          = StaticFallback::none;
    int            newton_iterations = 0;
  };

  /// Symmetric 2×2, compression positive.
  using Matrix2 = Eigen::Matrix2d;
  /// dσ/dε in Mandel notation (xx, yy, √2·xy): symmetric for an elastic RVE.
  using Tangent3 = Eigen::Matrix3d;

  class PeriodicRve
  {
  public:
    /// Checks the specification (throws InputError naming the field).
    explicit PeriodicRve(RveSpec spec);

    /// The state, β, S_MH and d50 of `prepared` with the increment settings of
    /// `spec` (rate, relaxation, damping; the time step is recomputed only when
    /// base.dt_safety differs): one preparation, several accuracy settings.
    PeriodicRve(RveSpec spec, const PeriodicRve &prepared);

    /// Generation, consolidation and bonding in spec.formation, ending at the
    /// isotropic σ' = spec.sigma, tightly relaxed and committed. Throws
    /// InputError if a stage cannot reach its stress within max_relax_steps.
    void prepare(const PreparationProgress &progress = {});
    /// The in-situ formation at the in-plane effective stress tensor σ'
    /// (compression positive, σ'xx and σ'yy > 0): the host sand consolidated to
    /// it by the cell servo (normal and shear components), the bonds formed
    /// there at spec.test_state, relaxed and committed. Whatever spec.formation says.
    void prepare_in_situ(const Matrix2 &sigma, const PreparationProgress &progress = {});

    /// Applies the strain increment (compression positive, symmetric part used)
    /// as a homogeneous cell deformation at spec.strain_rate (pausing on bond
    /// breaks if spec.pause_on_break), then relaxes until spec.relax_rule holds;
    /// returns σ. last_increment().converged: the rule held within max_relax_steps.
    Matrix2 apply_strain_increment(const Matrix2 &d_eps);

    /// Mixed control (the biaxial stress path): the axial strain increment
    /// d_eps_yy (compression positive) imposed at spec.strain_rate while the cell
    /// servo holds σxx at sigma_xx (compression positive) and σxy at zero, then
    /// relaxation with the servo on until the relaxation rule holds and |σxx/σ'xx
    /// − 1| < spec.stress_tolerance, |σxy| < spec.stress_tolerance·σ'xx. Returns σ.
    Matrix2 apply_mixed_increment(double d_eps_yy, double sigma_xx);

    /// Tangent by three forward strain probes (Mandel components, size
    /// spec.probe_strain), each on a copy of the current state.
    Tangent3 tangent() const;

    /// Love–Weber stress of the current state (compression positive).
    Matrix2 stress() const;

    struct State
    {
      dem::PeriodicSystem sys;
    };
    State save() const { return {sys_}; }
    void  restore(const State &s)
    {
      sys_ = s.sys;
      static_tangent_.clear();
    }
    /// The committed state: commit() takes a copy, rollback() returns to it.
    /// Both empty the static solver's tangent cache (StaticTangent), so that
    /// what follows a commit depends on the committed state alone.
    void commit()
    {
      committed_ = sys_;
      static_tangent_.clear();
    }
    void rollback()
    {
      sys_ = committed_;
      static_tangent_.clear();
    }

    /// HDF5 state file of the full state (particles, pair and bond histories,
    /// cell H and L, clocks, neighbour reference): read() continues bitwise.
    void write(const std::string &path) const;
    void read(const std::string &path);
    /// The same full state in memory (a checkpoint of an FE² Gauss point).
    void save(FlatState &f) const;
    void load(const FlatState &f);

    const dem::PeriodicSystem &system() const { return sys_; }
    dem::PeriodicSystem       &system() { return sys_; }
    const RveIncrementStats   &last_increment() const { return last_; }
    const RveSpec             &spec() const { return spec_; }
    double                     beta() const { return beta_; }
    double                     S_MH() const { return S_MH_; }
    double                     d50() const { return d50_; }

  private:
    RveSpec             spec_;
    dem::PeriodicSystem sys_, committed_;
    RveIncrementStats   last_;
    StaticTangent       static_tangent_; ///< the static increments' factorised tangent (a cache)
    double              beta_ = 0, S_MH_ = 0, d50_ = 0;

    struct Servo; // the lateral/shear stress control of a mixed increment
    /// The end of every preparation: a tight relaxation, the cost of the
    /// preparation since (steps0, updates0) in last_increment(), commit.
    void finish_preparation(std::uint64_t steps0, std::uint64_t updates0);
    /// The message of a preparation stage that did not reach `target` within max_relax_steps.
    [[noreturn]] void stage_failed(const char *stage, const std::string &target, const char *stress_name) const;
    /// Relaxes with L = 0 (or the servo) until the relaxation rule holds; true if it did.
    bool relax(RelaxRule rule, double tol, std::uint64_t &steps, const Servo *servo, const Matrix2 &s_start);
    /// Loads for n steps at the cell's L (the servo's components refreshed each
    /// step), pausing on bond breaks when asked; returns the pause steps.
    std::uint64_t load(std::uint64_t n, const Servo *servo, const Matrix2 &s_start);
    Matrix2       increment(const Matrix2 &E, const Servo *servo);
    /// The static increment (StaticIncrement) of the symmetric strain E:
    /// applied and true if it answered; false with the state untouched.
    bool   static_increment(const Matrix2 &E);
    double tol() const
    {
      return spec_.relax_rule == RelaxRule::unbalanced_force ? spec_.ufr_tolerance : spec_.stress_change_tolerance;
    }
  };

  /// Homogenised Love–Weber stress of a periodic system as a 2×2 matrix.
  Matrix2 stress_matrix(const dem::PeriodicSystem &sys);

  /// Writes / reads the full state of a periodic system as named arrays and
  /// attributes (particles_*, pairs_*, bonds_*, breaks_*, cell_*, reference_*),
  /// into an Hdf5File or a FlatState.
  template <class Sink>
  void write_state(Sink &f, const dem::PeriodicSystem &sys);
  template <class Source>
  void read_state(const Source &f, dem::PeriodicSystem &sys);
} // namespace mhbs::micro
