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
#include <fstream>
#include <iostream>
#include <filesystem>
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
    const auto S_values = prm.real_list("campaign/S_MH_values", RealRange::open(0, 1));
    prm.real_list("campaign/sigma_w_values", RealRange::positive()); // validated here, used by biaxial
    if (prm.real_list("campaign/sigma3_values", RealRange::positive()).size() < 2)
      throw InputError("campaign/sigma3_values", "'" + prm.string("campaign/sigma3_values") + "'",
                       "allowed: at least two values (c and phi come from the peak t-s line)");
    if (S_values.empty())
      throw InputError("campaign/S_MH_values", "''", "allowed: at least one saturation");

    std::vector<fit::CampaignRecord> records;
    nlohmann::json                   samples = nlohmann::json::array();
    std::uint64_t                    updates = 0;
    double                           wall    = 0;
    for (double S : S_values)
      {
        ParameterSet sub;
        declare_biaxial(sub);
        sub.copy_values_from(prm);
        std::ostringstream name;
        name << "S_MH_" << S;
        sub.set("state/S_MH", std::to_string(S));
        sub.set("test/sigma_w_values", prm.string("campaign/sigma_w_values"));
        sub.set("test/sigma3_values", prm.string("campaign/sigma3_values"));
        sub.set("output/snapshot_strains", "");
        // A plain sub-directory of the campaign's working directory, which is
        // swapped into place as a whole when the campaign succeeds.
        OutputDirectory dir(ctx.output->file(name.str()), "biaxial", {}, false);
        dir.set_work_path(ctx.output->file(name.str()), "");
        if (ctx.mpi_rank == 0)
          std::filesystem::create_directories(dir.work_path());
        RunContext     sub_ctx{&dir, false, ctx.mpi_rank, ctx.mpi_size};
        nlohmann::json s = run_biaxial(sub, sub_ctx);
        if (ctx.mpi_rank == 0)
          write_file_atomically(dir.file("summary.json"), s.dump(2) + "\n");
        updates += s["contact_updates"].get<std::uint64_t>();
        wall += s["wall_time_s"].get<double>();
        for (const auto &run : s["runs"])
          {
            fit::CampaignRecord r;
            r.state.hydrate = {run["sigma_w"].get<double>(), prm.real("state/T"), prm.real("state/rho")};
            r.state.S_MH    = run["S_MH"].get<double>();
            r.state.sigma3  = run["sigma3"].get<double>();
            r.E50           = run["E50"].get<double>();
            r.c = r.phi = std::nan("");
            for (const auto &f : s["peak_fits"])
              if (f["sigma_w"].get<double>() == r.state.hydrate.sigma_w)
                r.c = f["c"].get<double>(), r.phi = f["phi"].get<double>();
            records.push_back(r);
          }
        samples.push_back({{"S_MH_target", S}, {"beta", s["beta"]}, {"directory", name.str()},
                           {"peak_fits", s["peak_fits"]}});
      }

    fit::MacroLawConstants k;
    k.S_MH0          = prm.real("bond/S_MH0");
    const auto fits  = fit::fit_laws(records, k);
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
          std::cerr << "campaign: fit " << f.law << " (" << f.quantity << ", " << f.points
                    << " points): R^2 = " << f.r2 << "\n";
      }
    return {{"tests", records.size()},
            {"samples", samples},
            {"laws", fits_json(fits)},
            {"contact_updates", updates},
            {"wall_time_s", wall},
            {"files", {"campaign.csv", "surrogate.prm"}}};
  }
} // namespace mhbs::app
