// The one interface between the FE solver and every constitutive model (linear
// elastic, Mohr–Coulomb surrogate, DEM RVE, adaptive), in the spirit of MFront's
// generic behaviour: (committed state, strain increment) → (stress, tangent, trial
// state); commit() at a converged load step, rollback() otherwise. The FE code never
// looks inside a model. No deal.II here.
#pragma once

#include <Eigen/Dense>

#include <memory>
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
  constexpr int mandel_index(int i, int j)
  {
    return i == j ? i : (i + j == 1 ? 5 : (i + j == 2 ? 4 : 3));
  }

  struct MaterialResponse
  {
    Mandel6  stress  = Mandel6::Zero();  ///< σ at the end of the increment [Pa]
    Tangent6 tangent = Tangent6::Zero(); ///< consistent tangent dσ/dε [Pa]
  };

  class MaterialPoint
  {
  public:
    virtual ~MaterialPoint() = default;

    /// Stress and consistent tangent for the total strain increment `d_strain`
    /// accumulated since the last commit(). Sets the trial state; may be called
    /// many times per load step (every Newton iteration) from the same committed state.
    virtual MaterialResponse update(const Mandel6 &d_strain) = 0;
    /// The trial state becomes the committed state.
    virtual void commit() = 0;
    /// Discards the trial state (load-step cutback).
    virtual void rollback() = 0;

    virtual Mandel6 committed_stress() const = 0;
    /// Accumulated equivalent plastic strain of the trial state (0 for elastic models).
    virtual double equivalent_plastic_strain() const { return 0.0; }
    /// Whether the last update() left the elastic domain.
    virtual bool yielding() const { return false; }
    /// A short name ("elastic", "mohr_coulomb", "dem_rve", ...) for output.
    virtual const char *model_name() const = 0;
    virtual std::unique_ptr<MaterialPoint> clone() const = 0;

    /// Appends the committed state to `out` (checkpoints).
    virtual void save_state(std::vector<double> &out) const = 0;
    /// Reads a state written by save_state() of the same model; trial := committed.
    /// Returns the position after it.
    virtual const double *restore_state(const double *in) = 0;
  };

  /// Isotropic linear elasticity in Mandel notation: C = λ I⊗I + 2μ I.
  inline Tangent6 isotropic_elastic_tangent(double E, double nu)
  {
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    Tangent6     C      = 2 * mu * Tangent6::Identity();
    C.topLeftCorner<3, 3>().array() += lambda;
    return C;
  }
} // namespace mhbs::macro
