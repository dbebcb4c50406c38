// Adaptive modelling (issue 10 §2): a Gauss point that runs the Mohr–Coulomb
// surrogate while the surrogate can be trusted, and a DEM RVE from then on.
//
// The criterion is the surrogate's mobilised strength. With t = τ_max of the
// in-plane stress and t_f = c cos φ + s sin φ its Mohr–Coulomb strength at the
// mean stress s, the point switches when t / t_f ≥ 1 − m (m: switch_margin),
// i.e. the surrogate's trial_yield_margin() = t/t_f − 1 ≥ −m, evaluated on the
// converged trial state of a load step (MobilisedStrengthCriterion, behind the
// SwitchCriterion interface of macro/switch_criterion.h). Why this is safe: inside t/t_f < 1 − m the surrogate is
// elastic, and a bonded DEM sample is near-linear there too (bonds break first
// near the peak: 0.007 % RVE error before breaks, README "The RVE"), so the
// surrogate's error is its elastic-constant error; where bonds break and the
// response turns non-linear (t/t_f → 1), the point already runs the DEM. m is
// chosen from the measured error-vs-threshold table of `mhbs compare`.
//
// A switch discards the step's trial state; the DEM point starts from the
// committed (start-of-step) stress, to which a copy of the prepared RVE is
// consolidated (DemRvePoint::at_stress), and the driver recomputes the step:
// Newton never sees a model change within a step. The point stays DEM.
//
// Switching ahead (refine_ahead(), `switch_ahead`): before a load step, the
// same criterion on the surrogate's trial state under the last committed strain
// increment scaled to the coming load increment. Under a monotonic drawdown the
// steps are alike, so most switches are predicted and their steps solved once
// instead of twice; a point switched ahead starts from the same committed
// stress as one switched after the step, at most one step earlier.
#pragma once

#include "macro/dem_rve_point.h"
#include "macro/material_point.h"
#include "macro/mohr_coulomb.h"
#include "macro/switch_criterion.h"

#include <functional>
#include <memory>
#include <mutex>

namespace mhbs::macro
{
  /// The DEM RVE prototype of one formation state, prepared on first use and
  /// shared by every adaptive point cloned from one prototype (thread-safe).
  class DemPrototypeSource
  {
  public:
    explicit DemPrototypeSource(std::function<std::unique_ptr<DemRvePoint>()> prepare)
      : prepare_(std::move(prepare))
    {}
    const DemRvePoint &get() const;

  private:
    std::function<std::unique_ptr<DemRvePoint>()> prepare_;
    mutable std::once_flag                        once_;
    mutable std::unique_ptr<DemRvePoint>          prototype_;
  };

  class AdaptivePoint final : public MaterialPoint
  {
  public:
    /// `surrogate`: the point's Mohr–Coulomb model at the in-situ stress; `dem`:
    /// where its RVE comes from; `criterion`: when it switches, asked with the
    /// surrogate's trial state (e.g. MobilisedStrengthCriterion).
    AdaptivePoint(std::unique_ptr<MohrCoulombPoint> surrogate, std::shared_ptr<const DemPrototypeSource> dem,
                  std::shared_ptr<const SwitchCriterion> criterion, bool switch_ahead = true);
    AdaptivePoint(const AdaptivePoint &o);

    bool refine_if_needed() override;
    bool refine_ahead(double increment_ratio) override;
    int  switch_step() const override { return switch_step_; }
    bool runs_dem() const { return dem_ != nullptr; }

    void                     commit() override;
    void                     rollback() override;
    Mandel6                  committed_stress() const override { return active().committed_stress(); }
    double                   equivalent_plastic_strain() const override { return active().equivalent_plastic_strain(); }
    bool                     yielding() const override { return active().yielding(); }
    double                   yield_margin() const override { return active().yield_margin(); }
    double                   stress_accuracy() const override { return active().stress_accuracy(); }
    Tangent6                 elastic_tangent() const override { return active().elastic_tangent(); }
    const char              *model_name() const override { return "adaptive"; }
    const char              *active_model() const override { return active().model_name(); }
    std::vector<std::string> write_snapshot(const std::string &stem) const override
    {
      return active().write_snapshot(stem);
    }
    MaterialDiagnostics            diagnostics() const override { return active().diagnostics(); }
    std::unique_ptr<MaterialPoint> clone() const override { return std::make_unique<AdaptivePoint>(*this); }

    /// integers: [runs DEM, load steps committed, switch step, then the active
    /// model's integers]; reals: [the last committed strain increment (6, for
    /// refine_ahead()), then the active model's reals].
    ModelState save_state() const override;
    void       restore_state(const ModelState &state) override;

  protected:
    MaterialResponse compute(const Mandel6 &d_strain, TangentRequest tangent) override;
    std::uint64_t    contact_updates() const override { return dem_ ? dem_->cost().contact_updates : 0; }
    std::uint64_t    dem_updates() const override { return dem_ ? dem_->cost().updates : 0; }

  private:
    MaterialPoint       &active() { return dem_ ? static_cast<MaterialPoint &>(*dem_) : *surrogate_; }
    const MaterialPoint &active() const { return dem_ ? static_cast<const MaterialPoint &>(*dem_) : *surrogate_; }
    /// Switches to a copy of the RVE consolidated to the committed stress.
    void switch_to_dem();

    std::unique_ptr<MohrCoulombPoint>         surrogate_;
    std::unique_ptr<DemRvePoint>              dem_; ///< null until the switch
    std::shared_ptr<const DemPrototypeSource> source_;
    std::shared_ptr<const SwitchCriterion>    criterion_;
    bool                                      ahead_;
    int                                       steps_committed_ = 0, switch_step_ = -1;
    Mandel6 trial_increment_ = Mandel6::Zero(); ///< the strain increment of the trial state
    Mandel6 last_increment_  = Mandel6::Zero(); ///< that of the last committed step
  };
} // namespace mhbs::macro
