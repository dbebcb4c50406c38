#pragma once

#include "apps/command.h"
#include "macro/wellbore.h"

namespace mhbs::app
{
  void           declare_wellbore(ParameterSet &prm);
  /// The wellbore parameters as the solver sees them (material resolved from the
  /// surrogate laws or given explicitly); `surrogate` receives the law values used.
  macro::WellboreParameters read_wellbore(const ParameterSet &prm, nlohmann::json *material_info);
  nlohmann::json run_wellbore_command(const ParameterSet &prm, RunContext &ctx);
  /// summary.json of one wellbore run.
  nlohmann::json wellbore_summary(const macro::WellboreParameters &p, const macro::WellboreResult &r);
} // namespace mhbs::app
