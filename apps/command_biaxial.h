// `mhbs biaxial`: the paper's bonded DEM biaxial test (§4.1) on micro/biaxial_test.
#pragma once

#include "apps/command.h"

namespace mhbs::app
{
  void           declare_biaxial(ParameterSet &prm);
  nlohmann::json run_biaxial(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
