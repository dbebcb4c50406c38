// `mhbs calibrate`'s procedure: the RVE of the FE² model prepared at several
// confining stresses σ3' (macro::prepare_rve_at, hence here and not in fit/,
// which macro/ depends on), a biaxial path on each (in parallel), the
// Mohr–Coulomb surrogate fitted to them (fit/rve_calibration). No deal.II.
#pragma once

#include "fit/rve_calibration.h"
#include "micro/rve.h"

#include <cstddef>
#include <functional>
#include <vector>

namespace mhbs::macro
{
  struct RveCalibrationSettings
  {
    fit::PathSettings     path;
    fit::SurrogateOptions surrogate;
    double                nu_zz   = 0; ///< out-of-plane ν of the prepared isotropic state
    int                   threads = 1; ///< paths at once (the results do not depend on it)
    /// rve formation in_situ: the in-plane effective stress at which the RVE of
    /// every path forms (compression positive: the wellbore's in-situ state),
    /// before the cell servo takes it to the path's σ3'. Zero: each path's RVE
    /// forms at its own σ3'.
    micro::Matrix2 formation_stress = micro::Matrix2::Zero();
  };

  /// Called once per finished path, one call at a time (any thread, any order).
  using PathFinished = std::function<void(std::size_t index, const fit::CalibrationPath &)>;

  struct RveCalibration
  {
    std::vector<fit::CalibrationPath> paths; ///< in the order of the σ3'
    fit::Surrogate                    surrogate;
    double                            wall_s = 0; ///< the paths and the fit [s]
  };

  /// prepare_rve_at the isotropic σ3' (tension-positive Mandel σ0 = −σ3' in xx
  /// and yy, −2 ν_zz σ3' in zz) — or, in situ with a formation stress, at that
  /// stress and then consolidated to σ3' — then fit::follow_biaxial_path.
  fit::CalibrationPath run_calibration_path(const micro::RveSpec &spec, double sigma3, double nu_zz,
                                            const fit::PathSettings &set,
                                            const micro::Matrix2    &formation_stress = micro::Matrix2::Zero());

  /// The paths at every σ3' (the first error rethrown after all have ended) and
  /// the surrogate fitted to them.
  RveCalibration calibrate_rve(const micro::RveSpec &spec, const std::vector<double> &sigma3s,
                               const RveCalibrationSettings &settings, const PathFinished &finished = {});
} // namespace mhbs::macro
