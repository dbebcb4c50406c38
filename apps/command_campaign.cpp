// `mhbs campaign`: biaxial tests over S_MH × σw × σ3' (one bonded sample per
// S_MH, every σw and σ3' sheared from a copy of it), E50 per test and c, φ per
// (S_MH, σw) from the peak t–s line, then the least-squares fits of the
// macroscopic laws: campaign.csv, surrogate.prm, one sub-directory per S_MH.
#include "apps/command_campaign.h"

#include "apps/command_biaxial.h"
#include "apps/command_fit.h"
#include "fit/law_fits.h"
#include "micro/input_error.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace mhbs::app
{
  void declare_campaign(ParameterSet &prm)
  {
    declare_biaxial(prm);
    prm.declare_string("campaign/S_MH_values", "0.3, 0.4, 0.5", "hydrate saturations, one bonded sample each");
    prm.declare_string("campaign/sigma_w_values", "5e6, 10e6, 15e6, 20e6", "backpressures [Pa]");
    prm.declare_string("campaign/sigma3_values", "1e6, 2e6, 3e6",
                       "effective confining pressures [Pa]; >= 2 for c and phi");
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
    // One sub-directory per saturation, named by its exact value: refuse repeats.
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

    std::vector<fit::CampaignRecord> records;
    nlohmann::json                   samples = nlohmann::json::array();
    std::uint64_t                    updates = 0;
    double                           wall    = 0;
    for (double S : S_values)
      {
        ParameterSet sub;
        declare_biaxial(sub);
        sub.copy_values_from(prm);
        // Exact in both: the shortest text that reads back as S.
        const std::string S_text = to_string_exact(S), name = "S_MH_" + S_text;
        sub.set("state/S_MH", S_text);
        sub.set("test/sigma_w_values", prm.string("campaign/sigma_w_values"));
        sub.set("test/sigma3_values", prm.string("campaign/sigma3_values"));
        sub.set("output/snapshot_strains", "");
        // A plain sub-directory of the campaign's working directory, which is
        // swapped into place as a whole when the campaign succeeds.
        OutputDirectory dir(ctx.output->file(name), "biaxial", {}, false);
        dir.set_work_path(ctx.output->file(name), "");
        if (ctx.mpi_rank == 0)
          std::filesystem::create_directories(dir.work_path());
        RunContext         sub_ctx{&dir, false, ctx.mpi_rank, ctx.mpi_size};
        const BiaxialTests tests = run_biaxial_tests(sub, sub_ctx);
        if (ctx.mpi_rank == 0)
          write_file_atomically(dir.file("summary.json"), tests.summary.dump(2) + "\n");
        updates += tests.contact_updates;
        wall += tests.wall_time_s;
        for (const BiaxialRun &run : tests.runs)
          {
            fit::CampaignRecord r;
            r.state.hydrate = {run.sigma_w, prm.real("state/T"), prm.real("state/rho")};
            r.state.S_MH    = run.result.S_MH;
            r.state.sigma3  = run.sigma3;
            r.E50           = run.result.E50;
            r.c = r.phi = std::nan("");
            for (const auto &[sigma_w, line] : tests.strength_lines)
              if (sigma_w == run.sigma_w)
                r.c = line.c, r.phi = line.phi_deg;
            records.push_back(r);
          }
        samples.push_back(
            {{"S_MH_target", S}, {"beta", tests.beta}, {"directory", name}, {"peak_fits", tests.summary["peak_fits"]}});
      }

    fit::MacroLawConstants k;
    k.S_MH0         = S_MH0;
    const auto fits = fit::fit_laws(records, k);
    if (ctx.mpi_rank == 0)
      {
        std::ostringstream table;
        table << "# mhbs campaign: one row per biaxial test; c, phi from the peak t-s line of its (S_MH, "
                 "sigma_w) group\n"
              << fit::campaign_table_header();
        for (const auto &r : records)
          table << fit::campaign_table_row(r);
        write_file_atomically(ctx.output->file("campaign.csv"), table.str());
        write_file_atomically(ctx.output->file("surrogate.prm"), fit::surrogate_prm(k, fits, "campaign.csv"));
        for (const auto &f : fits)
          std::cerr << "campaign: fit " << f.law << " (" << f.quantity << ", " << f.points << " points): R^2 = " << f.r2
                    << "\n";
      }
    return {{"tests", records.size()},    {"samples", samples},  {"laws", fits_json(fits)},
            {"contact_updates", updates}, {"wall_time_s", wall}, {"files", {"campaign.csv", "surrogate.prm"}}};
  }
} // namespace mhbs::app
