// `mhbs biaxial`: the paper's bonded DEM biaxial test (§4.1) on micro/biaxial_test.
#pragma once

#include "apps/command.h"
#include "micro/biaxial_test.h"
#include "micro/strength_envelope.h"

#include <cstdint>
#include <vector>

namespace mhbs::app
{
  void declare_biaxial(ParameterSet &prm);

  /// One shear test of a run: its state and micro/'s result.
  struct BiaxialRun
  {
    double               sigma_w; ///< test backpressure [Pa] (NaN for host sand)
    double               sigma3;  ///< confining effective stress [Pa]
    double               peak_s;  ///< s at the peak of t [Pa]
    micro::BiaxialResult result;
  };

  /// Everything `mhbs biaxial` measured, typed (for `campaign`), and its summary.json.
  struct BiaxialTests
  {
    std::vector<BiaxialRun> runs; ///< σw-major, σ3' inner
    /// Per test σw (in order), the peak strength line over σ3' (with ≥ 2 σ3' values).
    std::vector<std::pair<double, micro::StrengthLine>> strength_lines;
    double                                              beta            = 0;
    std::uint64_t                                       contact_updates = 0;
    double                                              wall_time_s     = 0;
    nlohmann::json                                      summary;
  };

  BiaxialTests   run_biaxial_tests(const ParameterSet &prm, RunContext &ctx);
  nlohmann::json run_biaxial(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
