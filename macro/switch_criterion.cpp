#include "macro/switch_criterion.h"

#include "micro/input_error.h"

namespace mhbs::macro
{
  MobilisedStrengthCriterion::MobilisedStrengthCriterion(double switch_margin)
    : margin_(switch_margin)
  {
    require(margin_ >= 0 && margin_ <= 1, "adaptive/switch_margin", margin_, "allowed: 0 <= margin <= 1");
  }
} // namespace mhbs::macro
