// When an adaptive point leaves its surrogate for the finer model: a decision
// of its own, asked with the surrogate's trial state (after an update, before
// commit), so that the adaptive point neither copies nor commits its surrogate
// to ask it. Criteria are immutable and shared by every clone of a point.
#pragma once

#include "macro/mohr_coulomb.h"

namespace mhbs::macro
{
  class SwitchCriterion
  {
  public:
    virtual ~SwitchCriterion() = default;
    /// Whether the surrogate's trial state calls for the finer model.
    virtual bool crosses(const MohrCoulombPoint &surrogate) const = 0;
  };

  /// The mobilised strength (macro/adaptive_point.h): the trial state yields,
  /// or its t/t_f reaches 1 − m, i.e. trial_yield_margin() ≥ −m.
  class MobilisedStrengthCriterion final : public SwitchCriterion
  {
  public:
    /// `switch_margin` m ∈ [0, 1] (adaptive/switch_margin; 1: always).
    explicit MobilisedStrengthCriterion(double switch_margin);
    bool crosses(const MohrCoulombPoint &surrogate) const override
    {
      return surrogate.yielding() || surrogate.trial_yield_margin() >= -margin_;
    }

  private:
    double margin_;
  };
} // namespace mhbs::macro
