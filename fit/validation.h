// `mhbs validate`'s procedure (issue 34): the periodic RVE against the walled
// biaxial test of the same material along the same path. The walled test is the
// paper's (micro/biaxial_series at its sample size); the RVE is the same bonded
// material in a square periodic cell (micro/rve), its lateral stress held at σ3'
// by the cell servo while the axial strain is imposed at the walled test's
// strain rate (fit/rve_calibration's biaxial path). Per run the same measures
// from the same post-processing; per size the mean, sample standard deviation
// and standard error over the seeds, and the agreement of each RVE size with the
// walled test: |difference| ≤ 2 standard errors of the difference.
// Compression positive, SI units, angles in degrees. No deal.II, no files.
#pragma once

#include "fit/campaign.h"
#include "fit/rve_calibration.h"
#include "micro/biaxial_test.h"
#include "micro/rve.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace mhbs::fit
{
  /// The material, the path and the RVE's increment size.
  struct ValidationSpec
  {
    micro::BiaxialSpec  biaxial;            ///< the walled test, and the material both share
    micro::HydrateState state;              ///< the test state (σw, T, ρ)
    double              sigma3    = 1e6;    ///< confining effective stress of both [Pa]
    double              increment = 2.5e-4; ///< axial strain of one RVE mixed increment [-]
  };

  /// The measures of one run (both kinds), in this order in every table.
  struct Measure
  {
    enum Index : int
    {
      peak_t,               ///< largest t of the curve [Pa]
      axial_strain_at_peak, ///< its axial strain [-]
      E50,                  ///< secant of q to half its peak [Pa]: step level (walled), increment level (RVE)
      dilatancy_angle,      ///< ψ from the peak to the end: sin ψ = Δε_v / (Δε_a − Δε_lat) [deg]
      residual_t,           ///< mean t over the last 10 % of the axial strain [Pa]
      intact_at_peak,       ///< intact bonds / bonds formed at the peak [-]
      count
    };
  };
  inline constexpr int measure_count = Measure::count;
  /// The names of the measures (CSV columns, summary keys), in Measure order.
  const std::array<const char *, measure_count> &measure_names();

  /// One planned run and, once finished, its curve, measures and cost.
  struct ValidationRun
  {
    bool        periodic  = false; ///< false: the walled test
    std::size_t particles = 0;
    long        seed      = 0;
    std::string name; ///< walled_seed_<k> or rve_<n>_seed_<k>
    bool        done = false;
    /// Logarithmic strains since the start of the shear (the walled test's
    /// engineering strains converted), compression positive, ε_v dilation positive.
    std::vector<PathPoint>            curve;
    std::array<double, measure_count> values{};
    double                            sigma3_mean = 0, sigma3_max_deviation = 0; ///< lateral stress over the curve
    std::uint64_t                     contact_updates = 0;                       ///< preparation included
    double                            wall_time_s     = 0;
  };

  /// Size-major: the walled test over the seeds, then each RVE size over them.
  std::vector<ValidationRun> plan_validation(std::size_t walled_particles, const std::vector<std::size_t> &sizes,
                                             const std::vector<long> &seeds);

  /// The RVE of the material: the walled test's bonded sample (grains, contact,
  /// damping, bonding) with `particles` disks in a square cell, switched to
  /// spec.state, consolidated to σ3', loaded at the walled test's strain rate
  /// (pausing on bond breaks if it does).
  micro::RveSpec validation_rve_spec(const ValidationSpec &spec, std::size_t particles, long seed);

  /// Runs a planned run (any thread): its curve, measures and cost.
  ValidationRun run_validation(const ValidationSpec &spec, const ValidationRun &planned);

  /// The measures and the lateral stress of a curve (the post-processing of both
  /// kinds); E50 is the curve's (the walled run then takes its step-level one).
  void measure_curve(ValidationRun &run, double sigma3);

  /// Mean, sample standard deviation and standard error sd/√n over the finite
  /// values (sd and se NaN below two).
  struct Estimate
  {
    Scatter scatter;
    double  standard_error = std::numeric_limits<double>::quiet_NaN();
  };
  Estimate estimate(const std::vector<double> &x);

  /// An RVE size against the walled test: d = mean_rve − mean_walled, its
  /// standard error √(se_rve² + se_walled²), and whether |d| ≤ 2 se_d (false
  /// where se_d is undefined: fewer than two seeds on a side).
  struct Agreement
  {
    double difference = 0, standard_error = std::numeric_limits<double>::quiet_NaN();
    bool   defined = false, agrees = false;
  };
  Agreement agreement(const Estimate &rve, const Estimate &walled);

  /// One kind and size over its seeds.
  struct ValidationGroup
  {
    bool                                 periodic  = false;
    std::size_t                          particles = 0, n = 0;
    std::array<Estimate, measure_count>  measures;
    std::array<Agreement, measure_count> against_walled; ///< for RVE groups
    double                               contact_updates_mean = 0, wall_time_mean_s = 0;
  };
  /// The walled group first, then the RVE sizes in plan order (finished runs only).
  std::vector<ValidationGroup> validation_groups(const std::vector<ValidationRun> &runs);

  /// validation.csv (one row per group and measure), runs.csv (one per run),
  /// curves.csv (every curve point of every run).
  std::string validation_csv(const std::vector<ValidationGroup> &groups);
  std::string runs_csv(const std::vector<ValidationRun> &runs);
  std::string curves_csv(const std::vector<ValidationRun> &runs);
} // namespace mhbs::fit
