// `mhbs calibrate`: the Mohr–Coulomb surrogate fitted to the FE² RVE (issue 10
// §1). The RVE of sections rve/ and state/ (the one `material/model = dem_rve`
// puts at every Gauss point, prepared by macro::prepare_rve_at) is driven through
// plane-strain biaxial paths at several confining stresses σ3'; E, ν, c, φ, ψ
// from their peaks, E50 and probed tangents -> calibration.csv, curves.csv and
// surrogate.prm (a `material` subsection usable after an FE² .prm file).
#pragma once

#include "apps/command.h"

namespace mhbs::app
{
  void           declare_calibrate(ParameterSet &prm);
  nlohmann::json run_calibrate(const ParameterSet &prm, RunContext &ctx);
} // namespace mhbs::app
