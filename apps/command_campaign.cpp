// `mhbs campaign`: biaxial tests over seeds × S_MH × σw × σ3' (one bonded sample
// per seed and S_MH, every σw and σ3' sheared from a copy of it), E50 per test and
// c, φ per (seed, S_MH, σw) from the peak t–s line, their scatter over the seeds,
// then the least-squares fits of the macroscopic laws: campaign.csv,
// campaign_stats.csv, surrogate.prm, one sub-directory per sample.
//
// A finished sample is recorded in checkpoint_campaign.json, so an interrupted
// campaign continues with `--resume` from the next sample (README "Campaign").
#include "apps/command_campaign.h"

#include "apps/command_biaxial.h"
#include "apps/command_fit.h"
#include "fit/law_fits.h"
#include "micro/input_error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <tuple>

namespace mhbs::app
{
  namespace
  {
    const char *checkpoint_name = "checkpoint_campaign.json";

    /// One finished sample: its tests as campaign rows, and what the summary says of it.
    struct CampaignSample
    {
      long                             seed     = 0;
      double                           S_target = 0;
      std::string                      directory;
      std::vector<fit::CampaignRecord> records;
      std::vector<double>              peak_t; ///< per record [Pa]
      nlohmann::json                   entry;  ///< the summary's `samples[]` item
      std::uint64_t                    contact_updates = 0;
      double                           wall_time_s     = 0;
    };

    // JSON has no NaN (c, φ of a group without a line): null stands for it.
    nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
    double         number(const nlohmann::json &j) { return j.is_null() ? std::nan("") : j.get<double>(); }

    nlohmann::json sample_json(const CampaignSample &s)
    {
      nlohmann::json rows = nlohmann::json::array();
      for (std::size_t i = 0; i < s.records.size(); ++i)
        {
          const auto &r = s.records[i];
          rows.push_back({r.state.hydrate.sigma_w, r.state.hydrate.T, r.state.hydrate.rho, r.state.S_MH, r.state.sigma3,
                          number(r.E50), number(r.c), number(r.phi), number(s.peak_t[i])});
        }
      return {{"seed", s.seed},
              {"S_MH_target", s.S_target},
              {"directory", s.directory},
              {"rows", rows},
              {"entry", s.entry},
              {"contact_updates", s.contact_updates},
              {"wall_time_s", s.wall_time_s}};
    }

    CampaignSample sample_from_json(const nlohmann::json &j)
    {
      CampaignSample s;
      s.seed = j.at("seed").get<long>(), s.S_target = j.at("S_MH_target").get<double>();
      s.directory = j.at("directory").get<std::string>(), s.entry = j.at("entry");
      s.contact_updates = j.at("contact_updates").get<std::uint64_t>();
      s.wall_time_s     = j.at("wall_time_s").get<double>();
      for (const auto &row : j.at("rows"))
        {
          fit::CampaignRecord r;
          r.state.hydrate = {row.at(0).get<double>(), row.at(1).get<double>(), row.at(2).get<double>()};
          r.state.S_MH = row.at(3).get<double>(), r.state.sigma3 = row.at(4).get<double>();
          r.E50 = number(row.at(5)), r.c = number(row.at(6)), r.phi = number(row.at(7));
          r.seed = s.seed;
          s.records.push_back(r);
          s.peak_t.push_back(number(row.at(8)));
        }
      return s;
    }

    /// The parameters that define the campaign's results (everything but output/*).
    nlohmann::json defining_parameters(const ParameterSet &prm)
    {
      nlohmann::json p = nlohmann::json::object();
      for (const auto &[path, value] : prm.values())
        if (path.rfind("output/", 0) != 0 && path != "campaign/stop_after_samples" &&
            path != "campaign/parallel_samples")
          p[path] = value;
      return p;
    }

    /// With --resume: the samples the interrupted campaign finished, after checking
    /// that it ran the same problem. Samples finished outside the working directory
    /// (resuming a completed DIR) are copied in, so the result is whole.
    std::vector<CampaignSample> resumed_samples(const ParameterSet &prm, const RunContext &ctx)
    {
      if (ctx.resume_from.empty())
        return {};
      namespace fs            = std::filesystem;
      const std::string  path = (fs::path(ctx.resume_from) / checkpoint_name).string();
      std::ifstream      in(path);
      nlohmann::json     j;
      std::ostringstream text;
      text << in.rdbuf();
      try
        {
          j = nlohmann::json::parse(text.str());
        }
      catch (const std::exception &)
        {
          throw InputError("--resume", path, "unreadable campaign checkpoint; allowed: run without --resume");
        }
      const nlohmann::json now = defining_parameters(prm), then = j.value("parameters", nlohmann::json::object());
      for (const auto &[key, value] : now.items())
        if (!then.contains(key) || then[key] != value)
          throw InputError(key, value.get<std::string>(),
                           "changed since the interrupted campaign (was '" +
                               (then.contains(key) ? then[key].get<std::string>() : std::string("not set")) +
                               "'); allowed: the same parameters with --resume, or a run without it");
      std::vector<CampaignSample> done;
      for (const auto &s : j.at("samples"))
        done.push_back(sample_from_json(s));
      if (fs::path(ctx.resume_from) != fs::path(ctx.output->work_path()) && ctx.mpi_rank == 0)
        for (const auto &s : done)
          fs::copy(fs::path(ctx.resume_from) / s.directory, ctx.output->file(s.directory),
                   fs::copy_options::recursive | fs::copy_options::overwrite_existing);
      return done;
    }

    /// The finished samples, in plan order (the caller holds the lock).
    void write_checkpoint(const ParameterSet &prm, const RunContext &ctx, const std::vector<CampaignSample> &plan,
                          const std::vector<bool> &finished)
    {
      if (ctx.mpi_rank != 0)
        return;
      nlohmann::json samples = nlohmann::json::array();
      for (std::size_t i = 0; i < plan.size(); ++i)
        if (finished[i])
          samples.push_back(sample_json(plan[i]));
      write_file_atomically(ctx.output->file(checkpoint_name),
                            nlohmann::json{{"parameters", defining_parameters(prm)}, {"samples", samples}}.dump(1) +
                                "\n");
    }

    /// Generates, bonds and shears one planned sample (seed, S_target, directory)
    /// in its sub-directory: every σw × σ3' test of the campaign. Workers call it
    /// at once: it only reads `prm` (const reads of a ParameterSet are thread-safe).
    CampaignSample run_sample(const ParameterSet &prm, const RunContext &ctx, CampaignSample s)
    {
      ParameterSet sub;
      declare_biaxial(sub);
      sub.copy_values_from(prm);
      sub.set("sample/seed", std::to_string(s.seed));
      sub.set("state/S_MH", to_string_exact(s.S_target));
      sub.set("test/sigma_w_values", prm.string("campaign/sigma_w_values"));
      sub.set("test/sigma3_values", prm.string("campaign/sigma3_values"));
      sub.set("output/snapshot_strains", "");
      const double T = prm.real("state/T"), rho = prm.real("state/rho");
      // A plain sub-directory of the campaign's working directory, which is
      // swapped into place as a whole when the campaign succeeds.
      OutputDirectory dir(ctx.output->file(s.directory), "biaxial", {}, false);
      dir.set_work_path(ctx.output->file(s.directory), "");
      if (ctx.mpi_rank == 0)
        std::filesystem::create_directories(dir.work_path());
      RunContext         sub_ctx{&dir, false, ctx.mpi_rank, ctx.mpi_size, "", ""};
      const BiaxialTests tests = run_biaxial_tests(sub, sub_ctx);
      if (ctx.mpi_rank == 0)
        write_file_atomically(dir.file("summary.json"), tests.summary.dump(2) + "\n");
      s.contact_updates = tests.series.contact_updates, s.wall_time_s = tests.series.wall_time_s;
      for (const micro::BiaxialSeriesRun &run : tests.series.runs)
        {
          fit::CampaignRecord r;
          r.state.hydrate = {run.sigma_w, T, rho};
          r.state.S_MH    = run.result.S_MH;
          r.state.sigma3  = run.sigma3;
          r.E50           = run.result.E50;
          r.seed          = s.seed;
          r.c = r.phi = std::nan("");
          for (const micro::BiaxialSeriesLine &l : tests.series.lines)
            if (l.sigma_w == run.sigma_w)
              r.c = l.line.c, r.phi = l.line.phi_deg;
          s.records.push_back(r);
          s.peak_t.push_back(run.result.peak_t);
        }
      s.entry = {{"seed", s.seed},
                 {"S_MH_target", s.S_target},
                 {"beta", tests.series.beta},
                 {"directory", s.directory},
                 {"peak_fits", tests.summary["peak_fits"]}};
      return s;
    }

    /// Mean and sample standard deviation (NaN below two values) of the finite x.
    struct Scatter
    {
      double mean = std::nan(""), sd = std::nan("");
      int    n = 0;
    };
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

    /// Seed scatter per state (S_MH target, σw, σ3'): one row per state, E50 and
    /// peak t per test, c and φ of the state's peak lines (one per seed).
    std::pair<std::string, nlohmann::json> state_statistics(const std::vector<CampaignSample> &samples)
    {
      using Key = std::tuple<double, double, double>;
      std::map<Key, std::vector<std::array<double, 5>>> groups; // S_MH, E50, peak t, c, φ
      std::vector<Key>                                  order;
      for (const auto &s : samples)
        for (std::size_t i = 0; i < s.records.size(); ++i)
          {
            const auto &r = s.records[i];
            const Key   k{s.S_target, r.state.hydrate.sigma_w, r.state.sigma3};
            if (!groups.count(k))
              order.push_back(k);
            groups[k].push_back({{r.state.S_MH, r.E50, s.peak_t[i], r.c, r.phi}});
          }
      std::ostringstream csv;
      csv << "# mhbs campaign: scatter over the seeds per state (sd: sample standard deviation, n: seeds)\n"
          << "S_MH_target[-],sigma_w[Pa],sigma3[Pa],n[-],S_MH_mean[-],E50_mean[Pa],E50_sd[Pa],peak_t_mean[Pa],"
             "peak_t_sd[Pa],c_mean[Pa],c_sd[Pa],phi_mean[deg],phi_sd[deg]\n";
      csv.precision(10);
      nlohmann::json json = nlohmann::json::array();
      for (const Key &k : order)
        {
          const auto         &g = groups[k];
          std::vector<double> col[5];
          for (const auto &v : g)
            for (int q = 0; q < 5; ++q)
              col[q].push_back(v[q]);
          Scatter sc[5];
          for (int q = 0; q < 5; ++q)
            sc[q] = scatter(col[q]);
          const auto [S, sw, s3] = k;
          csv << S << ',' << sw << ',' << s3 << ',' << g.size() << ',' << sc[0].mean;
          for (int q = 1; q < 5; ++q)
            csv << ',' << sc[q].mean << ',' << sc[q].sd;
          csv << '\n';
          json.push_back({{"S_MH_target", S},
                          {"sigma_w", sw},
                          {"sigma3", s3},
                          {"n", g.size()},
                          {"E50", {number(sc[1].mean), number(sc[1].sd)}},
                          {"peak_t", {number(sc[2].mean), number(sc[2].sd)}},
                          {"c", {number(sc[3].mean), number(sc[3].sd)}},
                          {"phi", {number(sc[4].mean), number(sc[4].sd)}}});
        }
      return {csv.str(), json};
    }
  } // namespace

  void declare_campaign(ParameterSet &prm)
  {
    declare_biaxial(prm);
    prm.declare_string("campaign/S_MH_values", "0.3, 0.4, 0.5", "hydrate saturations, one bonded sample each");
    prm.declare_string("campaign/sigma_w_values", "5e6, 10e6, 15e6, 20e6", "backpressures [Pa]");
    prm.declare_string("campaign/sigma3_values", "1e6, 2e6, 3e6",
                       "effective confining pressures [Pa]; >= 2 for c and phi");
    prm.declare_string("campaign/seeds", "",
                       "generation seeds, one sample per seed and S_MH: the scatter over them is the error bar "
                       "(empty: sample/seed alone)");
    prm.declare_integer("campaign/parallel_samples", 1, 1, 64,
                        "samples run at once, one thread each (results are the same for any value)");
    prm.declare_integer("campaign/stop_after_samples", 0, 0, 1000000,
                        "stop after this many finished samples (0: run them all); the output then holds the "
                        "checkpoint, and the same command with --resume continues it");
  }

  nlohmann::json run_campaign(const ParameterSet &prm, RunContext &ctx)
  {
    // The laws are fitted over S_MH and σw, which host sand has not.
    if (!prm.boolean("bond/enabled"))
      throw InputError("bond/enabled", "false",
                       "a campaign fits the laws of hydrate-bonded sand over S_MH and sigma_w; allowed: true "
                       "(host sand: mhbs biaxial --set bond/enabled=false)");
    const auto S_values = prm.real_list("campaign/S_MH_values", RealRange::open(0, 1));
    prm.real_list("campaign/sigma_w_values", RealRange::positive()); // validated here, used by biaxial
    if (prm.real_list("campaign/sigma3_values", RealRange::positive()).size() < 2)
      throw InputError("campaign/sigma3_values", "'" + prm.string("campaign/sigma3_values") + "'",
                       "allowed: at least two values (c and phi come from the peak t-s line)");
    if (S_values.empty())
      throw InputError("campaign/S_MH_values", "''", "allowed: at least one saturation");
    // One sub-directory per sample, named by its exact values: refuse repeats.
    const double S_MH0 = prm.real("bond/S_MH0");
    for (std::size_t a = 0; a < S_values.size(); ++a)
      {
        if (!(S_values[a] > S_MH0))
          throw InputError("campaign/S_MH_values", "'" + prm.string("campaign/S_MH_values") + "'",
                           "allowed: saturations above bond/S_MH0 = " + to_string_exact(S_MH0) + " (" +
                               to_string_exact(S_values[a]) + " is not)");
        for (std::size_t b = 0; b < a; ++b)
          if (S_values[a] == S_values[b])
            throw InputError("campaign/S_MH_values", "'" + prm.string("campaign/S_MH_values") + "'",
                             "allowed: distinct saturations (" + to_string_exact(S_values[a]) + " is given twice)");
      }
    std::vector<long> seeds;
    for (double x : prm.real_list("campaign/seeds", RealRange::closed(0, 2147483647)))
      {
        if (x != std::floor(x) || std::find(seeds.begin(), seeds.end(), long(x)) != seeds.end())
          throw InputError("campaign/seeds", "'" + prm.string("campaign/seeds") + "'",
                           "allowed: distinct integers 0 ... 2147483647");
        seeds.push_back(long(x));
      }
    const bool one_seed = seeds.empty();
    if (one_seed)
      seeds.push_back(prm.integer("sample/seed"));

    // The plan: one sample per seed and saturation, in this order.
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
    std::vector<bool> finished(plan.size(), false);
    const auto        resumed = resumed_samples(prm, ctx);
    for (const auto &r : resumed)
      {
        const auto it =
            std::find_if(plan.begin(), plan.end(), [&](const auto &p) { return p.directory == r.directory; });
        if (it == plan.end())
          throw InputError("--resume", r.directory,
                           "the checkpoint holds a sample this campaign does not plan; allowed: run without --resume");
        *it = r, finished[std::size_t(it - plan.begin())] = true;
      }
    if (!resumed.empty())
      std::cerr << "mhbs campaign: resuming after " << resumed.size() << " finished sample(s)\n";

    // Samples are independent: `campaign/parallel_samples` workers take the next
    // unfinished one; each sample's results are the same whoever runs it. `lock`
    // guards the plan and the checkpoint.
    const std::size_t  stop    = std::size_t(prm.integer("campaign/stop_after_samples"));
    std::size_t        started = resumed.size(), next = 0;
    std::mutex         lock;
    std::exception_ptr failure;
    auto               worker = [&] {
      for (;;)
        {
          std::size_t i;
          {
            std::lock_guard<std::mutex> g(lock);
            while (next < plan.size() && finished[next])
              ++next;
            if (failure || next >= plan.size() || (stop > 0 && started >= stop))
              return;
            i = next++, ++started;
          }
          try
            {
              CampaignSample              s = run_sample(prm, ctx, plan[i]);
              std::lock_guard<std::mutex> g(lock);
              plan[i] = std::move(s), finished[i] = true;
              write_checkpoint(prm, ctx, plan, finished);
            }
          catch (...)
            {
              std::lock_guard<std::mutex> g(lock);
              if (!failure)
                failure = std::current_exception();
              return;
            }
        }
    };
    const long               workers = prm.integer("campaign/parallel_samples");
    std::vector<std::thread> pool;
    for (long w = 1; w < workers; ++w)
      pool.emplace_back(worker);
    worker();
    for (auto &t : pool)
      t.join();
    if (failure)
      std::rethrow_exception(failure);
    std::vector<CampaignSample> done;
    for (std::size_t i = 0; i < plan.size(); ++i)
      if (finished[i])
        done.push_back(plan[i]);
    const bool stopped = done.size() < plan.size();

    std::vector<fit::CampaignRecord> records;
    nlohmann::json                   samples = nlohmann::json::array();
    std::uint64_t                    updates = 0;
    double                           wall    = 0;
    for (const auto &s : done)
      {
        records.insert(records.end(), s.records.begin(), s.records.end());
        samples.push_back(s.entry);
        updates += s.contact_updates, wall += s.wall_time_s;
      }
    fit::MacroLawConstants k;
    k.S_MH0                  = S_MH0;
    const auto fits          = fit::fit_laws(records, k);
    const auto [stats, json] = state_statistics(done);
    if (ctx.mpi_rank == 0)
      {
        std::ostringstream table;
        table << "# mhbs campaign: one row per biaxial test; c, phi from the peak t-s line of its (seed, S_MH, "
                 "sigma_w) group\n"
              << fit::campaign_table_header();
        for (const auto &r : records)
          table << fit::campaign_table_row(r);
        write_file_atomically(ctx.output->file("campaign.csv"), table.str());
        write_file_atomically(ctx.output->file("campaign_stats.csv"), stats);
        write_file_atomically(ctx.output->file("surrogate.prm"), fit::surrogate_prm(k, fits, "campaign.csv"));
        // The fitted laws through the points (scripts/plot_campaign.py).
        write_file_atomically(ctx.output->file("law_curves.csv"), fit::law_curves_csv(k, fits, records));
        print_fits(fits, "campaign: fit");
      }
    return {{"tests", records.size()},
            {"complete", !stopped},
            {"seeds", seeds},
            {"samples", samples},
            {"states", json},
            {"laws", fits_json(fits)},
            {"contact_updates", updates},
            {"wall_time_s", wall},
            {"files", {"campaign.csv", "campaign_stats.csv", "law_curves.csv", "surrogate.prm"}}};
  }
} // namespace mhbs::app
