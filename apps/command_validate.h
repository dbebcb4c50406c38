// `mhbs validate`: the periodic RVE against the walled biaxial test (issue 34).
#pragma once

#include "apps/command.h"

namespace mhbs::app
{
  void           declare_validate(ParameterSet &prm);
  nlohmann::json run_validate(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
