// `mhbs campaign`: parameters, the checkpoint (--resume), one biaxial run per
// sample, campaign.csv, campaign_stats.csv, surrogate.prm, law_curves.csv,
// summary.json. The plan, the parallel samples, the scatter over the seeds and
// the law fits are fit/campaign and fit/law_fits.
//
// A finished sample is recorded in checkpoint_campaign.json, so an interrupted
// campaign continues with `--resume` from the next sample (README "Campaign").
#include "apps/command_campaign.h"

#include "apps/checkpoint.h"
#include "apps/command_biaxial.h"
#include "apps/command_fit.h"
#include "fit/campaign.h"
#include "micro/input_error.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace mhbs::app
{
  namespace
  {
    const char *checkpoint_name = "checkpoint_campaign.json";

    /// Per sample directory, the summary's `samples[]` item (null until finished).
    /// Filled with every planned directory first: workers then only assign.
    using SampleEntries = std::map<std::string, nlohmann::json>;

    // JSON has no NaN (c, φ of a group without a line): null stands for it.
    nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
    double         number(const nlohmann::json &j) { return j.is_null() ? std::nan("") : j.get<double>(); }

    nlohmann::json sample_json(const fit::CampaignSample &s, const nlohmann::json &entry)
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
              {"entry", entry},
              {"contact_updates", s.contact_updates},
              {"wall_time_s", s.wall_time_s}};
    }

    fit::CampaignSample sample_from_json(const nlohmann::json &j)
    {
      fit::CampaignSample s;
      s.seed = j.at("seed").get<long>(), s.S_target = j.at("S_MH_target").get<double>();
      s.directory       = j.at("directory").get<std::string>();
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

    /// What may change between a campaign and its --resume (besides output/*).
    const std::vector<std::string> free_parameters{"campaign/stop_after_samples", "campaign/parallel_samples"};

    /// With --resume: the samples the interrupted campaign finished (their entries
    /// into `entries`). Samples finished outside the working directory (resuming a
    /// completed DIR) are copied in, so the result is whole.
    std::vector<fit::CampaignSample> resumed_samples(const ParameterSet &prm, const RunContext &ctx,
                                                     SampleEntries &entries)
    {
      if (ctx.resume_from.empty())
        return {};
      namespace fs = std::filesystem;
      const nlohmann::json j =
          read_checkpoint(prm, (fs::path(ctx.resume_from) / checkpoint_name).string(), free_parameters, "campaign");
      std::vector<fit::CampaignSample> done;
      for (const auto &s : j.at("samples"))
        {
          done.push_back(sample_from_json(s));
          entries[done.back().directory] = s.at("entry");
        }
      if (fs::path(ctx.resume_from) != fs::path(ctx.output->work_path()) && ctx.mpi_rank == 0)
        for (const auto &s : done)
          fs::copy(fs::path(ctx.resume_from) / s.directory, ctx.output->file(s.directory),
                   fs::copy_options::recursive | fs::copy_options::overwrite_existing);
      return done;
    }

    /// The finished samples, in plan order (called under the campaign's lock).
    void write_checkpoint(const ParameterSet &prm, const RunContext &ctx, const fit::CampaignProgress &progress,
                          const SampleEntries &entries)
    {
      if (ctx.mpi_rank != 0)
        return;
      nlohmann::json samples = nlohmann::json::array();
      for (std::size_t i = 0; i < progress.plan.size(); ++i)
        if (progress.finished[i])
          samples.push_back(sample_json(progress.plan[i], entries.at(progress.plan[i].directory)));
      write_file_atomically(
          ctx.output->file(checkpoint_name),
          nlohmann::json{{"parameters", defining_parameters(prm, free_parameters)}, {"samples", samples}}.dump(1) +
              "\n");
    }

    /// Generates, bonds and shears one planned sample (seed, S_target, directory)
    /// in its sub-directory: every σw × σ3' test of the campaign. Workers call it
    /// at once: it only reads `prm` (const reads of a ParameterSet are thread-safe).
    fit::CampaignSample run_sample(const ParameterSet &prm, const RunContext &ctx, fit::CampaignSample s,
                                   nlohmann::json &entry)
    {
      ParameterSet sub;
      declare_biaxial(sub);
      sub.copy_values_from(prm);
      sub.set("sample/seed", std::to_string(s.seed));
      sub.set("state/S_MH", to_string_exact(s.S_target));
      sub.set("test/sigma_w_values", prm.string("campaign/sigma_w_values"));
      sub.set("test/sigma3_values", prm.string("campaign/sigma3_values"));
      sub.set("output/snapshot_strains", "");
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
      fit::record_series(s, tests.series, prm.real("state/T"), prm.real("state/rho"));
      entry = {{"seed", s.seed},
               {"S_MH_target", s.S_target},
               {"beta", tests.series.beta},
               {"directory", s.directory},
               {"peak_fits", tests.summary["peak_fits"]}};
      return s;
    }

    nlohmann::json states_json(const std::vector<fit::StateScatter> &states)
    {
      const auto     pair = [](const fit::Scatter &x) { return nlohmann::json{number(x.mean), number(x.sd)}; };
      nlohmann::json json = nlohmann::json::array();
      for (const auto &s : states)
        json.push_back({{"S_MH_target", s.S_target},
                        {"sigma_w", s.sigma_w},
                        {"sigma3", s.sigma3},
                        {"n", s.n},
                        {"E50", pair(s.E50)},
                        {"peak_t", pair(s.peak_t)},
                        {"c", pair(s.c)},
                        {"phi", pair(s.phi)}});
      return json;
    }

    /// The saturations of campaign/S_MH_values, checked (with the other lists).
    std::vector<double> campaign_saturations(const ParameterSet &prm)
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
      return S_values;
    }

    /// campaign/seeds, or sample/seed alone (`one_seed`).
    std::vector<long> campaign_seeds(const ParameterSet &prm, bool &one_seed)
    {
      std::vector<long> seeds = prm.distinct_integer_list("campaign/seeds", 0, 2147483647);
      one_seed                = seeds.empty();
      if (one_seed)
        seeds.push_back(prm.integer("sample/seed"));
      return seeds;
    }

    /// campaign.csv, campaign_stats.csv, surrogate.prm, law_curves.csv.
    void write_campaign_files(const RunContext &ctx, const std::vector<fit::CampaignRecord> &records,
                              const fit::MacroLawConstants &k, const std::vector<fit::LawFit> &fits,
                              const std::vector<fit::StateScatter> &states)
    {
      std::ostringstream table;
      table << "# mhbs campaign: one row per biaxial test; c, phi from the peak t-s line of its (seed, S_MH, "
               "sigma_w) group\n"
            << fit::campaign_table_header();
      for (const auto &r : records)
        table << fit::campaign_table_row(r);
      write_file_atomically(ctx.output->file("campaign.csv"), table.str());
      write_file_atomically(ctx.output->file("campaign_stats.csv"), fit::state_statistics_csv(states));
      write_file_atomically(ctx.output->file("surrogate.prm"), fit::surrogate_prm(k, fits, "campaign.csv"));
      // The fitted laws through the points (scripts/plot_campaign.py).
      write_file_atomically(ctx.output->file("law_curves.csv"), fit::law_curves_csv(k, fits, records));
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
    declare_work_queue_parameters(prm, "campaign/parallel_samples", "campaign/stop_after_samples", "samples");
  }

  nlohmann::json run_campaign(const ParameterSet &prm, RunContext &ctx)
  {
    const std::vector<double> S_values = campaign_saturations(prm);
    bool                      one_seed = false;
    const std::vector<long>   seeds    = campaign_seeds(prm, one_seed);
    SampleEntries             entries;
    const auto                plan     = fit::plan_campaign(seeds, S_values, one_seed);
    const auto                resumed  = resumed_samples(prm, ctx, entries);
    fit::CampaignProgress     progress = fit::resume_campaign(plan, resumed);
    for (const auto &s : plan)
      entries.emplace(s.directory, nullptr);
    if (!resumed.empty())
      std::cerr << "mhbs campaign: resuming after " << resumed.size() << " finished sample(s)\n";

    const auto run = [&](const fit::CampaignSample &s) { return run_sample(prm, ctx, s, entries.at(s.directory)); };
    const auto finished = [&](const fit::CampaignProgress &p) { write_checkpoint(prm, ctx, p, entries); };
    fit::run_campaign_samples(progress, prm.integer("campaign/parallel_samples"),
                              std::size_t(prm.integer("campaign/stop_after_samples")), run, finished);
    const std::vector<fit::CampaignSample> done = fit::finished_samples(progress);

    std::vector<fit::CampaignRecord> records;
    nlohmann::json                   samples = nlohmann::json::array();
    std::uint64_t                    updates = 0;
    double                           wall    = 0;
    for (const auto &s : done)
      {
        records.insert(records.end(), s.records.begin(), s.records.end());
        samples.push_back(entries.at(s.directory));
        updates += s.contact_updates, wall += s.wall_time_s;
      }
    fit::MacroLawConstants k;
    k.S_MH0           = prm.real("bond/S_MH0");
    const auto fits   = fit::fit_laws(records, k);
    const auto states = fit::state_statistics(done);
    if (ctx.mpi_rank == 0)
      {
        write_campaign_files(ctx, records, k, fits, states);
        print_fits(fits, "campaign: fit");
      }
    return {{"tests", records.size()},
            {"complete", done.size() == progress.plan.size()},
            {"seeds", seeds},
            {"samples", samples},
            {"states", states_json(states)},
            {"laws", fits_json(fits)},
            {"contact_updates", updates},
            {"wall_time_s", wall},
            {"files", {"campaign.csv", "campaign_stats.csv", "law_curves.csv", "surrogate.prm"}}};
  }
} // namespace mhbs::app
