#include "macro/adaptive_point.h"

#include "micro/input_error.h"

namespace mhbs::macro
{
  const DemRvePoint &DemPrototypeSource::get() const
  {
    std::call_once(once_, [this] { prototype_ = prepare_(); });
    return *prototype_;
  }

  AdaptivePoint::AdaptivePoint(std::unique_ptr<MohrCoulombPoint>         surrogate,
                               std::shared_ptr<const DemPrototypeSource> dem,
                               std::shared_ptr<const SwitchCriterion> criterion, bool switch_ahead)
    : surrogate_(std::move(surrogate))
    , source_(std::move(dem))
    , criterion_(std::move(criterion))
    , ahead_(switch_ahead)
  {}

  AdaptivePoint::AdaptivePoint(const AdaptivePoint &o)
    : MaterialPoint(o)
    , surrogate_(std::make_unique<MohrCoulombPoint>(*o.surrogate_))
    , dem_(o.dem_ ? std::make_unique<DemRvePoint>(*o.dem_) : nullptr)
    , source_(o.source_)
    , criterion_(o.criterion_)
    , ahead_(o.ahead_)
    , steps_committed_(o.steps_committed_)
    , switch_step_(o.switch_step_)
    , trial_increment_(o.trial_increment_)
    , last_increment_(o.last_increment_)
  {}

  MaterialResponse AdaptivePoint::compute(const Mandel6 &d_strain, TangentRequest tangent)
  {
    trial_increment_ = d_strain;
    return active().update(d_strain, tangent);
  }

  void AdaptivePoint::switch_to_dem()
  {
    surrogate_->rollback();
    dem_         = source_->get().at_stress(surrogate_->committed_stress());
    switch_step_ = steps_committed_ + 1;
  }

  bool AdaptivePoint::refine_if_needed()
  {
    if (dem_)
      return false;
    if (!criterion_->crosses(*surrogate_)) // the converged trial state of the step
      return false;
    switch_to_dem();
    return true;
  }

  bool AdaptivePoint::refine_ahead(double increment_ratio)
  {
    if (dem_ || !ahead_ || !(increment_ratio > 0) || last_increment_.isZero(0))
      return false;
    // The coming step predicted as the last one, scaled: a load step of a
    // monotonic drawdown strains a point much like the one before.
    MohrCoulombPoint trial(*surrogate_);
    trial.rollback();
    if (trial.update(increment_ratio * last_increment_, TangentRequest::none).status == UpdateStatus::failed)
      return false; // no prediction: the check after the step decides
    if (!criterion_->crosses(trial))
      return false;
    switch_to_dem();
    return true;
  }

  void AdaptivePoint::rollback()
  {
    active().rollback();
    trial_increment_ = Mandel6::Zero(); // the trial state is the committed one again
  }

  void AdaptivePoint::commit()
  {
    active().commit();
    last_increment_ = trial_increment_;
    ++steps_committed_;
  }

  ModelState AdaptivePoint::save_state() const
  {
    const ModelState inner = active().save_state();
    ModelState       st{model_name(),
                  {last_increment_.data(), last_increment_.data() + 6},
                  {dem_ ? 1 : 0, steps_committed_, switch_step_}};
    st.reals.insert(st.reals.end(), inner.reals.begin(), inner.reals.end());
    st.integers.insert(st.integers.end(), inner.integers.begin(), inner.integers.end());
    return st;
  }

  void AdaptivePoint::restore_state(const ModelState &st)
  {
    if (st.model != model_name() || st.integers.size() < 3 || (st.integers[0] != 0 && st.integers[0] != 1) ||
        st.reals.size() < 6)
      throw InputError("checkpoint", "a " + st.model + " state",
                       "allowed: a state of the model of this point, adaptive");
    const bool dem = st.integers[0] == 1;
    ModelState inner{dem ? "dem_rve" : "mohr_coulomb",
                     {st.reals.begin() + 6, st.reals.end()},
                     {st.integers.begin() + 3, st.integers.end()}};
    if (dem)
      {
        auto p = std::make_unique<DemRvePoint>(source_->get()); // the RVE's spec; its state comes next
        p->restore_state(inner);
        dem_ = std::move(p);
      }
    else
      {
        dem_.reset();
        surrogate_->restore_state(inner);
      }
    steps_committed_ = int(st.integers[1]);
    switch_step_     = int(st.integers[2]);
    for (int k = 0; k < 6; ++k)
      last_increment_[k] = st.reals[k];
    trial_increment_ = Mandel6::Zero();
  }
} // namespace mhbs::macro
