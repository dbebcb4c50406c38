#pragma once

#include "apps/command.h"

namespace mhbs::app
{
  void           declare_hydrate(ParameterSet &prm);
  nlohmann::json run_hydrate(const ParameterSet &prm, RunContext &ctx);
  void           declare_surrogate(ParameterSet &prm);
  nlohmann::json run_surrogate(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
