#pragma once

#include "apps/command.h"

namespace mhbs::app
{
  void           declare_compare(ParameterSet &prm);
  nlohmann::json run_compare(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
