// fit/campaign: the plan's directories, resumed samples in their places, the
// parallel workers (stop limit, resumed samples skipped, the first failure
// rethrown), the rows of a series and the seed scatter per state.
#include "fit/campaign.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

using namespace mhbs::fit;

namespace
{
  /// A finished sample: one row per σ3' at σw = 5 MPa, E50 from the seed.
  CampaignSample finished(CampaignSample s)
  {
    for (double s3 : {1e6, 2e6})
      {
        CampaignRecord r;
        r.state.hydrate = {5e6, 5, 1000};
        r.state.S_MH = s.S_target, r.state.sigma3 = s3;
        r.E50 = 1e8 * double(s.seed), r.c = 1e6, r.phi = 30, r.seed = s.seed;
        s.records.push_back(r), s.peak_t.push_back(s3);
      }
    return s;
  }
} // namespace

TEST(CampaignPlan, DirectoriesNameSaturationAndSeed)
{
  const auto one = plan_campaign({7}, {0.3, 0.5}, true);
  ASSERT_EQ(one.size(), 2u);
  EXPECT_EQ(one[0].directory, "S_MH_0.3");
  EXPECT_EQ(one[1].seed, 7);
  const auto two = plan_campaign({1, 2}, {0.3000001}, false);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].directory, "S_MH_0.3000001_seed_2");
}

TEST(CampaignPlan, ResumedSamplesTakeTheirPlacesAndUnknownOnesAreRefused)
{
  const auto plan = plan_campaign({1, 2}, {0.3, 0.5}, false);
  const auto p    = resume_campaign(plan, {finished(plan[2])});
  EXPECT_EQ(p.finished, (std::vector<bool>{false, false, true, false}));
  EXPECT_EQ(p.plan[2].records.size(), 2u);
  CampaignSample stranger = plan[0];
  stranger.directory      = "S_MH_0.4_seed_1";
  EXPECT_THROW(resume_campaign(plan, {stranger}), mhbs::InputError);
}

TEST(CampaignPlan, WorkersRunEachUnfinishedSampleOnceAndStopWhereTold)
{
  const auto plan = plan_campaign({1, 2, 3}, {0.3, 0.5}, false);
  for (long workers : {1L, 3L})
    {
      auto             p = resume_campaign(plan, {finished(plan[1])});
      std::atomic<int> runs{0};
      int              checkpoints = 0;
      run_campaign_samples(
          p, workers, 0,
          [&](const CampaignSample &s) {
            ++runs;
            return finished(s);
          },
          [&](const CampaignProgress &) { ++checkpoints; });
      EXPECT_EQ(runs, 5);
      EXPECT_EQ(checkpoints, 5);
      EXPECT_EQ(finished_samples(p).size(), 6u);
    }
  auto stopped = resume_campaign(plan, {finished(plan[0])});
  run_campaign_samples(stopped, 2, 3, [](const CampaignSample &s) { return finished(s); }, {});
  EXPECT_EQ(finished_samples(stopped).size(), 3u); // the resumed one counts
}

TEST(CampaignPlan, TheFirstFailureIsRethrown)
{
  auto p = resume_campaign(plan_campaign({1, 2}, {0.3}, false), {});
  EXPECT_THROW(run_campaign_samples(
                   p, 2, 0, [](const CampaignSample &) -> CampaignSample { throw std::runtime_error("sample"); }, {}),
               std::runtime_error);
}

TEST(CampaignPlan, ScatterOverTheSeedsPerState)
{
  std::vector<CampaignSample> done;
  for (auto s : plan_campaign({1, 3}, {0.4}, false))
    done.push_back(finished(s));
  const auto states = state_statistics(done);
  ASSERT_EQ(states.size(), 2u); // σ3' = 1 and 2 MPa
  EXPECT_EQ(states[0].sigma3, 1e6);
  EXPECT_EQ(states[0].n, 2u);
  EXPECT_DOUBLE_EQ(states[0].E50.mean, 2e8);
  EXPECT_DOUBLE_EQ(states[0].E50.sd, std::sqrt(2.0) * 1e8);
  EXPECT_TRUE(std::isnan(scatter({1.0}).sd));
  EXPECT_EQ(scatter({std::nan(""), 2.0}).n, 1);
  const std::string csv = state_statistics_csv(states);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
}
