#include "fit/campaign.h"

#include "fit/work_queue.h"
#include "micro/input_error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

namespace mhbs::fit
{
  std::vector<CampaignSample> plan_campaign(const std::vector<long> &seeds, const std::vector<double> &S_values,
                                            bool one_seed)
  {
    std::vector<CampaignSample> plan;
    for (long seed : seeds)
      for (double S : S_values)
        {
          CampaignSample s;
          s.seed = seed, s.S_target = S;
          // Exact: the shortest text that reads back as S.
          s.directory = "S_MH_" + to_string_exact(S) + (one_seed ? "" : "_seed_" + std::to_string(seed));
          plan.push_back(s);
        }
    return plan;
  }

  void record_series(CampaignSample &s, const micro::BiaxialSeries &series, double T, double rho)
  {
    s.contact_updates = series.contact_updates, s.wall_time_s = series.wall_time_s;
    for (const micro::BiaxialSeriesRun &run : series.runs)
      {
        CampaignRecord r;
        r.state.hydrate = {run.sigma_w, T, rho};
        r.state.S_MH    = run.result.S_MH;
        r.state.sigma3  = run.sigma3;
        r.E50           = run.result.E50;
        r.seed          = s.seed;
        r.c = r.phi = std::nan("");
        for (const micro::BiaxialSeriesLine &l : series.lines)
          if (l.sigma_w == run.sigma_w)
            r.c = l.line.c, r.phi = l.line.phi_deg;
        s.records.push_back(r);
        s.peak_t.push_back(run.result.peak_t);
      }
  }

  CampaignProgress resume_campaign(std::vector<CampaignSample> plan, const std::vector<CampaignSample> &resumed)
  {
    CampaignProgress p{std::move(plan), {}};
    p.finished.assign(p.plan.size(), false);
    for (const auto &r : resumed)
      {
        const auto it =
            std::find_if(p.plan.begin(), p.plan.end(), [&](const auto &s) { return s.directory == r.directory; });
        if (it == p.plan.end())
          throw InputError("--resume", r.directory,
                           "the checkpoint holds a sample this campaign does not plan; allowed: run without --resume");
        *it = r, p.finished[std::size_t(it - p.plan.begin())] = true;
      }
    return p;
  }

  void run_campaign_samples(CampaignProgress &progress, long workers, std::size_t stop_after, const RunSample &run,
                            const SampleFinished &finished)
  {
    run_work_queue<CampaignSample>(progress.plan, progress.finished, workers, stop_after, run, [&](std::size_t) {
      if (finished)
        finished(progress);
    });
  }

  std::vector<CampaignSample> finished_samples(const CampaignProgress &progress)
  {
    std::vector<CampaignSample> done;
    for (std::size_t i = 0; i < progress.plan.size(); ++i)
      if (progress.finished[i])
        done.push_back(progress.plan[i]);
    return done;
  }

  Scatter scatter(const std::vector<double> &x)
  {
    Scatter s;
    double  sum = 0, sq = 0;
    for (double v : x)
      if (std::isfinite(v))
        sum += v, ++s.n;
    if (s.n == 0)
      return s;
    s.mean = sum / s.n;
    for (double v : x)
      if (std::isfinite(v))
        sq += (v - s.mean) * (v - s.mean);
    if (s.n >= 2)
      s.sd = std::sqrt(sq / (s.n - 1));
    return s;
  }

  std::vector<StateScatter> state_statistics(const std::vector<CampaignSample> &samples)
  {
    using Key = std::tuple<double, double, double>;
    std::map<Key, std::array<std::vector<double>, 5>> groups; // S_MH, E50, peak t, c, φ
    std::vector<Key>                                  order;
    for (const auto &s : samples)
      for (std::size_t i = 0; i < s.records.size(); ++i)
        {
          const auto &r = s.records[i];
          const Key   k{s.S_target, r.state.hydrate.sigma_w, r.state.sigma3};
          if (!groups.count(k))
            order.push_back(k);
          auto &g = groups[k];
          g[0].push_back(r.state.S_MH), g[1].push_back(r.E50), g[2].push_back(s.peak_t[i]);
          g[3].push_back(r.c), g[4].push_back(r.phi);
        }
    std::vector<StateScatter> out;
    for (const Key &k : order)
      {
        const auto  &g = groups[k];
        StateScatter st;
        std::tie(st.S_target, st.sigma_w, st.sigma3) = k;
        st.n = g[0].size(), st.S_MH = scatter(g[0]), st.E50 = scatter(g[1]), st.peak_t = scatter(g[2]);
        st.c = scatter(g[3]), st.phi = scatter(g[4]);
        out.push_back(st);
      }
    return out;
  }

  std::string state_statistics_csv(const std::vector<StateScatter> &states)
  {
    std::ostringstream csv;
    csv << "# mhbs campaign: scatter over the seeds per state (sd: sample standard deviation, n: seeds)\n"
        << "S_MH_target[-],sigma_w[Pa],sigma3[Pa],n[-],S_MH_mean[-],E50_mean[Pa],E50_sd[Pa],peak_t_mean[Pa],"
           "peak_t_sd[Pa],c_mean[Pa],c_sd[Pa],phi_mean[deg],phi_sd[deg]\n";
    csv.precision(10);
    for (const StateScatter &s : states)
      {
        csv << s.S_target << ',' << s.sigma_w << ',' << s.sigma3 << ',' << s.n << ',' << s.S_MH.mean;
        for (const Scatter *x : {&s.E50, &s.peak_t, &s.c, &s.phi})
          csv << ',' << x->mean << ',' << x->sd;
        csv << '\n';
      }
    return csv.str();
  }
} // namespace mhbs::fit
