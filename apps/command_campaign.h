#pragma once

#include "apps/command.h"

namespace mhbs::app
{
  void           declare_campaign(ParameterSet &prm);
  nlohmann::json run_campaign(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
