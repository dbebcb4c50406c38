// `mhbs biaxial`: the paper's bonded DEM biaxial test (§4.1) on micro/biaxial_series.
#pragma once

#include "apps/command.h"
#include "micro/biaxial_series.h"

namespace mhbs::app
{
  void declare_biaxial(ParameterSet &prm);
  /// The walled test's specification from the parameters declare_biaxial declares.
  micro::BiaxialSpec read_biaxial_spec(const ParameterSet &prm, const micro::HydrateState &state);

  /// Everything `mhbs biaxial` measured, typed (for `campaign`), and its summary.json.
  struct BiaxialTests
  {
    micro::BiaxialSeries series;
    nlohmann::json       summary;
  };

  BiaxialTests   run_biaxial_tests(const ParameterSet &prm, RunContext &ctx);
  nlohmann::json run_biaxial(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
