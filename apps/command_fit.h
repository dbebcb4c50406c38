#pragma once

#include "apps/command.h"

namespace mhbs::app
{
  void           declare_fit(ParameterSet &prm);
  nlohmann::json run_fit(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
