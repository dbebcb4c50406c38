// The one interface between the FE solver and every constitutive model (linear
// elastic, Mohr–Coulomb surrogate, DEM RVE, adaptive), in the spirit of MFront's
// generic behaviour and MGIS's integrate(): (committed state, strain increment,
// tangent request) → (stress, tangent, status, trial state); commit() at a
// converged load step, rollback() otherwise. The FE code never looks inside a
// model: what post-processing needs (yielding, distance to strength, cost, state
// for checkpoints) comes through this interface. No deal.II here.
#pragma once

#include <Eigen/Dense>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace mhbs::macro
{
  /// Symmetric 3×3 tensors in Mandel notation (xx, yy, zz, √2·yz, √2·xz, √2·xy):
  /// inner products and 4th-order tangents stay tensorial. Inside macro/ the sign
  /// convention is the continuum one (tension positive); reports convert to the
  /// compression-positive convention of SPEC §4.
  using Mandel6  = Eigen::Matrix<double, 6, 1>;
  using Tangent6 = Eigen::Matrix<double, 6, 6>;

  /// Mandel index of the component (i, j), i, j ∈ {0, 1, 2}.
  constexpr int mandel_index(int i, int j) { return i == j ? i : (i + j == 1 ? 5 : (i + j == 2 ? 4 : 3)); }

  /// Which tangent an update must compute (MGIS's IntegrationType): a
  /// residual-only assembly asks for none, so an expensive model (a DEM RVE,
  /// whose tangent costs three more increments) does not compute one.
  enum class TangentRequest
  {
    none,       ///< stress only; `tangent` is left zero
    elastic,    ///< the elastic (or secant) stiffness
    consistent, ///< dσ/dΔε of the algorithm: quadratic Newton convergence
  };

  /// How an update went (MGIS integrate(): −1 / 0 / 1).
  enum class UpdateStatus
  {
    ok,         ///< the stress is as accurate as the model promises
    inaccurate, ///< a stress is returned but the model's own tolerance was not met
    failed,     ///< no usable stress: the caller must cut the step back
  };

  struct MaterialResponse
  {
    Mandel6      stress  = Mandel6::Zero();  ///< σ at the end of the increment [Pa]
    Tangent6     tangent = Tangent6::Zero(); ///< as requested [Pa]
    UpdateStatus status  = UpdateStatus::ok;
    /// Suggested ratio of a retried step to this one (< 1 after a failure; MGIS rdt).
    double step_ratio = 1.0;
  };

  /// The committed state of a model, tagged with the model's name: a checkpoint
  /// can hold any model (an RVE's integer and real arrays included) and record a
  /// switch between models (restore through the registry by `model`).
  struct ModelState
  {
    std::string               model;
    std::vector<double>       reals;
    std::vector<std::int64_t> integers;
  };

  /// What a model's updates cost, accumulated since construction.
  struct MaterialCost
  {
    std::uint64_t updates         = 0; ///< update() calls
    std::uint64_t contact_updates = 0; ///< DEM contact and bond evaluations (0 for continuum models)
    std::uint64_t dem_updates     = 0; ///< of the update() calls, those a DEM RVE answered

    MaterialCost &operator+=(const MaterialCost &o)
    {
      updates += o.updates, contact_updates += o.contact_updates, dem_updates += o.dem_updates;
      return *this;
    }
  };

  /// What a model can tell about its microstructure, for output (NaN where a
  /// model has none).
  struct MaterialDiagnostics
  {
    double intact_bond_fraction = std::numeric_limits<double>::quiet_NaN(); ///< intact / formed bonds [-]
    /// The same of the RVE the point started from (after its preparation) [-].
    double prepared_intact_bond_fraction = std::numeric_limits<double>::quiet_NaN();
    double coordination_number           = std::numeric_limits<double>::quiet_NaN(); ///< contacts per particle [-]
  };

  class MaterialPoint
  {
  public:
    virtual ~MaterialPoint() = default;

    /// Stress (and the requested tangent) for the total strain increment
    /// `d_strain` accumulated since the last commit(). Sets the trial state; may
    /// be called many times per load step (every Newton iteration) from the same
    /// committed state. A numerical failure is said in `status`, or thrown as
    /// mhbs::NumericalFailure (which the update pass turns into that status); any
    /// other exception is a bug or a bad input and ends the run.
    MaterialResponse update(const Mandel6 &d_strain, TangentRequest tangent = TangentRequest::consistent)
    {
      ++updates_;
      return compute(d_strain, tangent);
    }
    /// The trial state becomes the committed state.
    virtual void commit() = 0;
    /// Discards the trial state (load-step cutback).
    virtual void rollback() = 0;

    virtual Mandel6 committed_stress() const = 0;
    /// Accumulated equivalent plastic strain of the trial state (0 for elastic models).
    virtual double equivalent_plastic_strain() const { return 0.0; }
    /// Whether the last update (or, after commit/rollback, the committed step) left the elastic domain.
    virtual bool yielding() const { return false; }
    /// The model's own distance to its strength at the committed stress,
    /// dimensionless: < 0 inside, 0 on the strength surface. −∞ for a model
    /// without strength (linear elasticity).
    virtual double yield_margin() const { return -std::numeric_limits<double>::infinity(); }
    MaterialCost   cost() const { return {updates_, contact_updates(), dem_updates()}; }
    /// The accuracy of the returned stress as a fraction of the stress level (0:
    /// exact to round-off). A DEM RVE's stress is accurate to its relaxation
    /// criterion only: Newton cannot reduce the residual below this floor.
    virtual double stress_accuracy() const { return 0.0; }
    /// The elastic (for a DEM RVE: the probed) stiffness at the committed state.
    virtual Tangent6 elastic_tangent() const = 0;
    /// Writes a picture of the model's microstructure (a DEM RVE: particles and
    /// bonds as VTP) to files `stem`_*.vtp; returns the paths written (none for
    /// continuum models). Throws on an I/O error.
    virtual std::vector<std::string> write_snapshot(const std::string & /*stem*/) const { return {}; }
    /// Microstructure descriptors of the trial state (after commit: the committed one).
    virtual MaterialDiagnostics diagnostics() const { return {}; }
    /// The registry's name of the model ("elastic", "mohr_coulomb", "dem_rve", ...).
    virtual const char *model_name() const = 0;
    /// The model that computes the stress now: model_name(), except for a
    /// composite model (adaptive: its surrogate or its DEM RVE).
    virtual const char *active_model() const { return model_name(); }
    /// Adaptive modelling, called between load steps on the converged trial
    /// state: a model may decide that it is no longer accurate enough and switch
    /// to a finer one that starts from the committed state. Returns true if it
    /// switched; its trial state is then discarded and the caller must recompute
    /// the load step. Throws InputError if the finer model cannot start there.
    virtual bool refine_if_needed() { return false; }
    /// Adaptive modelling, called before a load step on the committed state: a
    /// model may switch to its finer one now when the step ahead, predicted as
    /// its last committed strain increment × `increment_ratio` (the coming load
    /// increment over the last), would make refine_if_needed() switch it after
    /// the step. A right prediction saves recomputing the step; a point it
    /// misses still switches after the step. Returns true if it switched.
    virtual bool refine_ahead(double /*increment_ratio*/) { return false; }
    /// The load step (1-based) whose recomputation first ran the finer model; −1: never switched.
    virtual int                            switch_step() const { return -1; }
    virtual std::unique_ptr<MaterialPoint> clone() const = 0;

    /// The committed state, tagged with model_name().
    virtual ModelState save_state() const = 0;
    /// Reads a state written by save_state() of the same model; trial := committed.
    /// Throws mhbs::InputError if the state is not this model's.
    virtual void restore_state(const ModelState &state) = 0;

  protected:
    virtual MaterialResponse compute(const Mandel6 &d_strain, TangentRequest tangent) = 0;
    virtual std::uint64_t    contact_updates() const { return 0; }
    /// update() calls a DEM RVE answered (0 for continuum models).
    virtual std::uint64_t dem_updates() const { return 0; }
    /// update() calls of this point so far.
    std::uint64_t update_count() const { return updates_; }
    /// For restore_state(): throws unless `state` is this model's with the given sizes.
    void check_state(const ModelState &state, std::size_t reals, std::size_t integers = 0) const;

  private:
    std::uint64_t updates_ = 0;
  };

  /// Isotropic linear elasticity in Mandel notation: C = λ I⊗I + 2μ I.
  inline Tangent6 isotropic_elastic_tangent(double E, double nu)
  {
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    Tangent6     C = 2 * mu * Tangent6::Identity();
    C.topLeftCorner<3, 3>().array() += lambda;
    return C;
  }
} // namespace mhbs::macro
