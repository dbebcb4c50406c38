// A periodic bonded DEM RVE behind the MaterialPoint interface: the FE² material
// point (SPEC §6–7). Each Gauss point owns a copy of a prepared RVE; the RVE
// gives the change of stress, σ = σ0 + (σ_RVE − σ_RVE,ref), so the in-situ stress
// σ0 of the FE model is reproduced exactly at zero strain. No deal.II.
#pragma once

#include "macro/material_point.h"
#include "micro/rve.h"

#include <cstdint>

namespace mhbs::macro
{
  /// When a DemRvePoint's probed tangent is refreshed: only at construction
  /// (cheap: clones copy it), at every commit (three more RVE increments per
  /// load step), or, `secant`, the prepared tangent corrected at every commit so
  /// that it reproduces the last step's stress change (secant_tangent(); free).
  enum class TangentRefresh
  {
    initial,
    committed,
    secant
  };

  /// The damped BFGS stiffness update of C0 (in plane, symmetric positive
  /// definite) by the step s = Δε, y = Δσ: C = C0 − C0 s sᵀC0 / sᵀC0s + ŷŷᵀ/ŷᵀs,
  /// which satisfies the secant condition C s = ŷ and leaves the C0-conjugate
  /// directions of s alone. ŷ = y while yᵀs ≥ floor · sᵀC0s; below (softening,
  /// past a peak) Powell's damping ŷ = θy + (1 − θ)C0 s holds the curvature
  /// along s at floor · sᵀC0s, so C stays positive definite. Returns C0 for a
  /// step too small to say anything (|s| = 0).
  Eigen::Matrix3d secant_tangent(const Eigen::Matrix3d &C0, const Eigen::Vector3d &s, const Eigen::Vector3d &y,
                                 double floor = 0.05);
  /// How successive updates of one load step drive the RVE. rollback: every
  /// update restarts from the committed state and applies the whole Δε, so σ
  /// is a function of Δε alone (bond breaks make it a discontinuous one).
  /// continue_trial: an update applies Δε − Δε_previous to the last trial
  /// state, so Newton's corrections are small increments (cheap) and σ depends
  /// on the iterates' path within the step (see the README).
  enum class NewtonPath
  {
    rollback,
    continue_trial
  };

  /// A DemRvePoint's own knobs, with the program's defaults: the one place they
  /// are set (MaterialSpec holds one; macro/rve_parameters.cpp declares rve/tangent,
  /// rve/newton_path and rve/max_strain_increment with these as defaults).
  /// The out-of-plane ν is not one of them: it is the material's Poisson ratio.
  struct DemRveSettings
  {
    TangentRefresh tangent       = TangentRefresh::initial;
    NewtonPath     path          = NewtonPath::continue_trial;
    double         max_increment = 0.01; ///< largest |Δε| (Frobenius, in plane) of one update [-]
  };
  inline bool operator==(const DemRveSettings &a, const DemRveSettings &b)
  {
    return a.tangent == b.tangent && a.path == b.path && a.max_increment == b.max_increment;
  }
  inline bool operator!=(const DemRveSettings &a, const DemRveSettings &b) { return !(a == b); }

  class DemRvePoint final : public MaterialPoint
  {
  public:
    using TangentRefresh = macro::TangentRefresh;
    using NewtonPath     = macro::NewtonPath;

    /// `prepared`: a PeriodicRve after prepare() (consolidated to the in-situ mean
    /// effective stress). `settings`: the program's by default. `nu_zz`: the
    /// plane-strain out-of-plane stress change is ν (Δσxx + Δσyy), which a 2D RVE
    /// does not give (the factory passes the material's Poisson ratio).
    DemRvePoint(const micro::PeriodicRve &prepared, const Mandel6 &initial_stress, const DemRveSettings &settings = {},
                double nu_zz = 0.3);

    /// Commits the RVE and, with TangentRefresh::committed, probes its tangent again.
    void                           commit() override;
    void                           rollback() override;
    Mandel6                        committed_stress() const override { return sigma_n_; }
    bool                           yielding() const override { return breaks_last_ > 0; }
    const char                    *model_name() const override { return "dem_rve"; }
    std::unique_ptr<MaterialPoint> clone() const override;
    /// The committed RVE (every particle, pair and bond history) and the point's
    /// own data: a restored point continues bitwise.
    ModelState save_state() const override;
    void       restore_state(const ModelState &state) override;

    MaterialDiagnostics diagnostics() const override;
    /// `stem`_particles.vtp and `stem`_bonds.vtp of the current RVE (cell coordinates).
    std::vector<std::string>  write_snapshot(const std::string &stem) const override;
    Tangent6                  elastic_tangent() const override { return C_; }
    double                    stress_accuracy() const override { return rve_.spec().stress_accuracy; }
    const micro::PeriodicRve &rve() const { return rve_; }
    const DemRveSettings     &settings() const { return settings_; }
    /// The probed tangent in use (Mandel, tension positive).
    const Tangent6 &probed_tangent() const { return C_; }
    /// A point of the same RVE and settings that starts at the stress σ (tension
    /// positive): the committed RVE consolidated by the cell servo to σ's in-plane
    /// part (skipped when it is already there within the stress tolerance, so
    /// that σ = this point's σ0 gives an identical point), relaxed, its tangent
    /// probed. The consolidation's contact updates are the new point's first
    /// cost. Throws InputError if the servo cannot reach σ (beyond the RVE's
    /// strength, or not compressive).
    std::unique_ptr<DemRvePoint> at_stress(const Mandel6 &sigma) const;

  protected:
    /// Applies Δε as a homogeneous cell deformation (quasi-static, relaxed): the
    /// whole Δε to the committed RVE (NewtonPath::rollback), or Δε − Δε_previous
    /// to the last trial RVE (continue_trial, the default). The tangent (elastic
    /// and consistent requests alike) is the probed RVE tangent: the prepared
    /// state's (TangentRefresh::initial, the default) or the last committed
    /// state's; secant-like, so Newton converges linearly on DEM points. An RVE that did not
    /// relax to its tolerance reports `inaccurate`; one that threw, `failed`.
    MaterialResponse compute(const Mandel6 &d_strain, TangentRequest tangent) override;
    std::uint64_t    contact_updates() const override { return contact_updates_; }
    std::uint64_t    dem_updates() const override { return update_count(); }

  private:
    void refresh_tangent();
    /// C_ from an in-plane 3×3 (xx, yy, √2 xy) tangent, with the out-of-plane rows.
    void     set_tangent(const Eigen::Matrix3d &c);
    Tangent6 plane_strain_tangent(const Eigen::Matrix3d &c) const;

    micro::PeriodicRve rve_;
    micro::Matrix2     rve_reference_; ///< RVE stress at construction (compression +)
    Mandel6            sigma0_, sigma_n_, sigma_;
    Mandel6            applied_    = Mandel6::Zero(); ///< Δε the trial RVE holds since the commit
    Tangent6           C_          = Tangent6::Zero();
    Eigen::Matrix3d    C_prepared_ = Eigen::Matrix3d::Zero(); ///< the first probe, in plane: secant's base
    DemRveSettings     settings_;
    double             nu_zz_;
    std::size_t        breaks_committed_ = 0, breaks_last_ = 0;
    std::size_t   breaks_committed_step_ = 0; ///< bonds broken in the last committed step: yielding() after a restart
    std::uint64_t contact_updates_       = 0;
    double        prepared_intact_       = 0; ///< intact-bond fraction of the RVE at construction
  };

  /// An RVE prepared for a Gauss point at the in-situ effective stress σ0
  /// (tension positive, in-plane part compressive). spec.formation in_situ: the
  /// host sand consolidated to σ0's in-plane tensor and bonded there. laboratory:
  /// prepared (bonded, σw switch) and consolidated isotropically to the mean
  /// in-plane σ', then, if σ0 is not isotropic in plane, consolidated by the cell
  /// servo to the full 2×2 tensor and relaxed. `spec.sigma` is replaced by the mean. Throws InputError if the
  /// stresses are beyond what the RVE resolves or the servo cannot reach them.
  micro::PeriodicRve prepare_rve_at(micro::RveSpec spec, const Mandel6 &sigma0,
                                    const micro::PreparationProgress &progress = {});

  /// Consolidates a prepared RVE by the cell servo to the full 2×2 stress
  /// `target` (compression positive) unless it is there already, then relaxes
  /// and commits. False if the servo did not reach it within max_relax_steps.
  bool consolidate_rve_to(micro::PeriodicRve &rve, const micro::Matrix2 &target);
} // namespace mhbs::macro
