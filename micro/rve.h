// The periodic, deforming bonded RVE as a material point (SPEC §6): a bonded
// sample in a periodic cell (dem::PeriodicCell) that takes a homogeneous strain
// increment through the cell's velocity gradient, relaxes to equilibrium and
// returns the homogenised Love–Weber stress. Compression positive (SPEC §4),
// like the rest of micro/: Δε > 0 shortens, σ > 0 compresses.
//
// Preparation re-uses the biaxial test's stages on the periodic engine:
// radius expansion in the cell, consolidation to the bonding pressure by a
// stress-controlled cell, bonding at σw = 4 MPa (β from the Eq 6 inverse for the
// target S_MH), σw switch, consolidation to the material point's isotropic σ'.
//
// The state is one PeriodicSystem (plain vectors): save()/restore() copy it;
// write()/read() put it in an HDF5 file and a read state continues bitwise.
#pragma once

#include "micro/biaxial_test.h"
#include "micro/consolidation.h"
#include "micro/dem/system.h"
#include "micro/flat_state.h"
#include "micro/hdf5_file.h"

#include <Eigen/Dense>

#include <cstdint>
#include <string>

namespace mhbs::micro
{
  struct RveSpec
  {
    /// Sample, contact law, damping, time step, bonding (S_MH, σw = 4 MPa state,
    /// t0 ratio) and the bonding pressure sigma_consolidation, as in the biaxial
    /// test. The defaults below make it a small square RVE.
    BiaxialSpec   base = default_base();
    HydrateState  test_state{4e6, 1.0, 900.0}; ///< σw switch to this state after bonding
    double        sigma            = 1e6;      ///< isotropic effective stress of the material point [Pa]
    double        strain_rate      = 1.0;      ///< cell strain rate of an increment [1/s]
    double        servo_gain       = 0.5;      ///< stress error removed per step, relative to the affine stiffness [-]
    double        servo_max_rate   = 5;        ///< cap on the consolidation strain rate [1/s]
    double        stress_tolerance = 0.002;    ///< consolidation: |σ/σ' − 1| [-]
    double        ufr_tolerance    = 2e-4;     ///< equilibrium: unbalanced-force ratio [-]
    std::uint64_t max_relax_steps  = 200000;
    double        probe_strain     = 1e-4; ///< tangent probe size (Mandel component) [-]
    /// The stress accuracy this RVE promises as a fraction of σ' (its noise floor
    /// after relaxation to ufr_tolerance) [-]: an FE² Newton stops at this floor.
    double stress_accuracy = 2e-3;

    static BiaxialSpec default_base()
    {
      BiaxialSpec b;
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
    double        inertial_number = 0; ///< I = ε̇ d50 √(ρ/p) of the loading
    double        ufr             = 0; ///< unbalanced-force ratio at the end
    bool          converged       = false;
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

    /// Generation, consolidation, bonding, σw switch, consolidation to σ'.
    void prepare();

    /// Applies the strain increment (compression positive, symmetric part used)
    /// as a homogeneous cell deformation at spec.strain_rate, then relaxes until
    /// the unbalanced-force ratio is below spec.ufr_tolerance; returns σ.
    Matrix2 apply_strain_increment(const Matrix2 &d_eps);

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
    void  restore(const State &s) { sys_ = s.sys; }
    /// The committed state: commit() takes a copy, rollback() returns to it.
    void commit() { committed_ = sys_; }
    void rollback() { sys_ = committed_; }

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
    double              beta_ = 0, S_MH_ = 0, d50_ = 0;

    std::uint64_t relax(std::uint64_t max_steps);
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
