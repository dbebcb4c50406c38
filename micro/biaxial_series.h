// A series of biaxial tests on one sample (`mhbs biaxial`, each sample of `mhbs
// campaign`): generated and bonded once, then every test state σw × σ3' sheared
// from a copy of it; with ≥ 2 σ3' the peak t–s line per σw. No deal.II.
#pragma once

#include "micro/biaxial_test.h"
#include "micro/dem/sample.h"
#include "micro/strength_envelope.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace mhbs::micro
{
  /// One shear test of a series: its state and its result.
  struct BiaxialSeriesRun
  {
    double        sigma_w    = 0; ///< test backpressure [Pa] (NaN for host sand)
    double        sigma3     = 0; ///< confining effective stress [Pa]
    double        peak_s     = 0; ///< s at the peak of t [Pa] (0 if no curve point is at the peak)
    double        phi_secant = 0; ///< secant friction angle of the peak [deg] (NaN unless peak_s > 0)
    BiaxialResult result;
  };

  /// The peak strength line over σ3' of one σw.
  struct BiaxialSeriesLine
  {
    double       sigma_w = 0; ///< as in BiaxialSeriesRun
    StrengthLine line;
    double       phi_secant = 0; ///< micro::fit_secant_angle over the peaks [deg]
  };

  struct BiaxialSeries
  {
    std::vector<BiaxialSeriesRun>  runs;  ///< σw-major, σ3' inner
    std::vector<BiaxialSeriesLine> lines; ///< per σw in order (with ≥ 2 σ3' values)
    double                         beta  = 0;
    std::uint64_t                  steps = 0, contact_updates = 0; ///< preparation counted once
    double                         wall_time_s = 0;
    dem::SizeStatistics            psd; ///< of the prepared sample
    double                         width = 0, height = 0, e_p = 0;
  };

  struct BiaxialSeriesCallbacks
  {
    BiaxialProgress progress; ///< preparation and every shear
    /// Before the shear of run `index` (1-based) of `count`, at the test σw, σ3'.
    std::function<void(std::size_t index, std::size_t count, double sigma_w, double sigma3)> run_started;
    /// The snapshots of a shear (BiaxialTest::shear), with its test σw, σ3'.
    std::function<void(double sigma_w, double sigma3, double strain, const dem::DemSystem &)> snapshot;
    std::function<void(const BiaxialSeriesRun &)>                                             run_finished;
  };

  /// Prepares `spec` once and shears it at every σw × σ3' (`state` gives T and
  /// ρ; host sand, `spec.bonded` false, at the first σw only).
  BiaxialSeries run_biaxial_series(const BiaxialSpec &spec, const HydrateState &state, std::vector<double> sigma_ws,
                                   const std::vector<double> &sigma3s, const BiaxialSeriesCallbacks &callbacks = {});
} // namespace mhbs::micro
