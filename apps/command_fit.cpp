// `mhbs fit`: least-squares fits of Eqs 8, 10a, 10b, 12, 14, 16 to a campaign
// table; writes the fitted constants as surrogate.prm (a `laws` section) and the
// fitted laws along σw as law_curves.csv (scripts/plot_campaign.py).
#include "apps/command_fit.h"

#include "apps/output_directory.h"
#include "apps/state_parameters.h"
#include "fit/law_fits.h"
#include "micro/input_error.h"

#include <algorithm>
#include <cmath>
#include <iostream>

namespace mhbs::app
{
  void declare_fit(ParameterSet &prm)
  {
    declare_law_constants(prm); // start values; S_MH0 is kept
    prm.declare_string("fit/table", "",
                       "campaign CSV: sigma_w[Pa],T[degC],rho[kg/m^3],S_MH[-],sigma3[Pa],E50[Pa],c[Pa],phi[deg]");
  }

  nlohmann::json fits_json(const std::vector<fit::LawFit> &fits)
  {
    nlohmann::json laws = nlohmann::json::object();
    for (const auto &f : fits)
      {
        nlohmann::json c = nlohmann::json::object(), se = nlohmann::json::object();
        for (std::size_t j = 0; j < f.names.size(); ++j)
          c[f.names[j]] = f.values[j], se[f.names[j]] = f.standard_errors[j];
        laws[f.law] = {
            {"quantity", f.quantity}, {"constants", c},     {"standard_errors", se},    {"r2", f.r2},
            {"rmse", f.rmse},         {"points", f.points}, {"converged", f.converged}, {"paper_form", f.paper}};
      }
    return laws;
  }

  namespace
  {
    /// The fitted laws along the table's σw range at each saturation group's mean
    /// S_MH (rows within 0.005 of each other, in table order) and each σ3' of the
    /// table: the curves `mhbs campaign` writes for its own table.
    std::string law_curves(const std::vector<fit::CampaignRecord> &records, const fit::MacroLawConstants &k,
                           const std::vector<fit::LawFit> &fits)
    {
      struct Group
      {
        double first, sum = 0;
        int    n = 0;
      };
      std::vector<Group>  groups;
      std::vector<double> sigma3;
      double              sw_min = INFINITY, sw_max = -INFINITY;
      for (const auto &r : records)
        {
          auto g = std::find_if(groups.begin(), groups.end(),
                                [&](const Group &q) { return std::abs(q.first - r.state.S_MH) < 0.005; });
          if (g == groups.end())
            g = groups.insert(groups.end(), Group{r.state.S_MH});
          g->sum += r.state.S_MH, ++g->n;
          if (std::find(sigma3.begin(), sigma3.end(), r.state.sigma3) == sigma3.end())
            sigma3.push_back(r.state.sigma3);
          sw_min = std::min(sw_min, r.state.hydrate.sigma_w), sw_max = std::max(sw_max, r.state.hydrate.sigma_w);
        }
      std::sort(sigma3.begin(), sigma3.end());
      std::vector<fit::MacroState> at;
      for (const auto &g : groups)
        for (double s3 : sigma3)
          {
            fit::MacroState st;
            st.hydrate = records.front().state.hydrate, st.S_MH = g.sum / g.n, st.sigma3 = s3;
            at.push_back(st);
          }
      return fit::law_curves_csv(k, fits, at, sw_min, sw_max);
    }
  } // namespace

  nlohmann::json run_fit(const ParameterSet &prm, RunContext &ctx)
  {
    const std::string table = prm.string("fit/table");
    if (table.empty())
      throw InputError("fit/table", "''", "allowed: the path of a campaign CSV (see mhbs fit --print-parameters)");
    const auto             records = fit::read_campaign_table(table);
    fit::MacroLawConstants k       = read_law_constants(prm);
    const auto             fits    = fit::fit_laws(records, k);
    if (ctx.mpi_rank == 0)
      {
        write_file_atomically(ctx.output->file("surrogate.prm"), fit::surrogate_prm(k, fits, table));
        write_file_atomically(ctx.output->file("law_curves.csv"), law_curves(records, k, fits));
        if (!ctx.json)
          for (const auto &f : fits)
            std::cerr << "fit: " << f.law << " (" << f.quantity << ", " << f.points << " points): R^2 = " << f.r2
                      << ", RMSE = " << f.rmse << "\n";
      }
    return {{"table", table},
            {"records", records.size()},
            {"laws", fits_json(fits)},
            {"files", {"surrogate.prm", "law_curves.csv"}}};
  }
} // namespace mhbs::app
