// `mhbs campaign`'s procedure: the plan (one sample per seed and S_MH), the
// samples run by parallel workers (each a micro/biaxial_series, run by the
// caller), their campaign rows, the seed scatter per state and the law fits.
// No deal.II, no files: the caller runs a sample and records checkpoints.
#pragma once

#include "fit/law_fits.h"
#include "micro/biaxial_series.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace mhbs::fit
{
  /// One planned sample and, once finished, its tests as campaign rows.
  struct CampaignSample
  {
    long                        seed     = 0;
    double                      S_target = 0;
    std::string                 directory; ///< S_MH_<S>[_seed_<seed>]
    std::vector<CampaignRecord> records;
    std::vector<double>         peak_t; ///< per record [Pa]
    std::uint64_t               contact_updates = 0;
    double                      wall_time_s     = 0;
  };

  /// One sample per seed and saturation, seed-major; a single seed (`one_seed`)
  /// leaves it out of the directory names.
  std::vector<CampaignSample> plan_campaign(const std::vector<long> &seeds, const std::vector<double> &S_values,
                                            bool one_seed);

  /// The rows of a finished sample from its series (T, ρ of the campaign):
  /// c and φ of the run's σw line, NaN without one.
  void record_series(CampaignSample &s, const micro::BiaxialSeries &series, double T, double rho);

  /// The plan with its finished samples: `finished[i]` says plan[i] holds results.
  struct CampaignProgress
  {
    std::vector<CampaignSample> plan;
    std::vector<bool>           finished;
  };

  /// Puts each resumed sample in its place of the plan (InputError on `--resume`
  /// if the plan has no such sample).
  CampaignProgress resume_campaign(std::vector<CampaignSample> plan, const std::vector<CampaignSample> &resumed);

  /// Runs a sample: its seed, S_target and directory are set (any thread).
  using RunSample = std::function<CampaignSample(const CampaignSample &planned)>;
  /// After each finished sample, one call at a time (e.g. a checkpoint).
  using SampleFinished = std::function<void(const CampaignProgress &)>;

  /// `workers` threads take the next unfinished sample until none is left or
  /// `stop_after` (0: no limit) have been started, the resumed ones included;
  /// each sample's results are the same whoever runs it. The first failure is
  /// rethrown once every worker has stopped.
  void run_campaign_samples(CampaignProgress &progress, long workers, std::size_t stop_after, const RunSample &run,
                            const SampleFinished &finished);

  /// The finished samples, in plan order.
  std::vector<CampaignSample> finished_samples(const CampaignProgress &progress);

  /// Mean and sample standard deviation (NaN below two values) of the finite x.
  struct Scatter
  {
    double mean = std::numeric_limits<double>::quiet_NaN(), sd = std::numeric_limits<double>::quiet_NaN();
    int    n = 0;
  };
  Scatter scatter(const std::vector<double> &x);

  /// The seed scatter of one state (S_MH target, σw, σ3'): E50 and peak t per
  /// test, c and φ of the state's peak lines (one per seed).
  struct StateScatter
  {
    double      S_target = 0, sigma_w = 0, sigma3 = 0;
    std::size_t n = 0;
    Scatter     S_MH, E50, peak_t, c, phi;
  };
  /// In the order the states first appear.
  std::vector<StateScatter> state_statistics(const std::vector<CampaignSample> &samples);
  /// campaign_stats.csv.
  std::string state_statistics_csv(const std::vector<StateScatter> &states);
} // namespace mhbs::fit
