// `mhbs fit`: least-squares fits of Eqs 8, 10a, 10b, 12, 14, 16 to a campaign
// table; writes the fitted constants as surrogate.prm (a `laws` section) and the
// fitted laws along σw as law_curves.csv (scripts/plot_campaign.py).
#include "apps/command_fit.h"

#include "apps/output_directory.h"
#include "fit/law_fits.h"
#include "fit/state_parameters.h"
#include "micro/input_error.h"

#include <cmath>
#include <iostream>
#include <sstream>

namespace mhbs::app
{
  void declare_fit(ParameterSet &prm)
  {
    fit::declare_law_constants(prm); // start values; S_MH0 is kept
    prm.declare_string("fit/table", "",
                       "campaign CSV: sigma_w[Pa],T[degC],rho[kg/m^3],S_MH[-],sigma3[Pa],E50[Pa],c[Pa],phi[deg]"
                       "[,seed[-]]; several, comma-separated, are fitted as one table (e.g. campaigns of "
                       "different seeds)");
    prm.declare_string("fit/free", "",
                       "comma-separated constants that a law takes as given (t1, t6 of E50_transition) to fit too; "
                       "their start values are laws/...");
  }

  nlohmann::json fits_json(const std::vector<fit::LawFit> &fits)
  {
    nlohmann::json laws = nlohmann::json::object();
    for (const auto &f : fits)
      {
        nlohmann::json c = nlohmann::json::object(), se = nlohmann::json::object();
        for (std::size_t j = 0; j < f.names.size(); ++j)
          c[f.names[j]] = f.values[j], se[f.names[j]] = f.standard_errors[j];
        const auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
        laws[f.law]       = {{"quantity", f.quantity},
                             {"constants", c},
                             {"standard_errors", se},
                             {"r2", f.r2},
                             {"rmse", f.rmse},
                             {"points", f.points},
                             {"converged", f.converged},
                             {"paper_form", f.paper},
                             {"states", f.states},
                             {"r2_ceiling", number(f.r2_ceiling)},
                             {"r2_means", number(f.r2_means)},
                             {"r2_means_expected", number(f.r2_means_expected)},
                             {"lack_of_fit", {{"F", number(f.lack_of_fit_F)}, {"p", number(f.lack_of_fit_p)}}}};
      }
    return laws;
  }

  void print_fits(const std::vector<fit::LawFit> &fits, const std::string &who)
  {
    for (const auto &f : fits)
      {
        std::cerr << who << ": " << f.law << " (" << f.quantity << ", " << f.points << " points): R^2 = " << f.r2
                  << ", RMSE = " << f.rmse;
        if (std::isfinite(f.r2_means))
          std::cerr << "; " << f.states << " states: R^2 of the means = " << f.r2_means
                    << " (a law right in the mean: ~" << f.r2_means_expected
                    << "), lack of fit p = " << f.lack_of_fit_p;
        std::cerr << "\n";
      }
  }

  namespace
  {
    /// The entries of "a, b,c" without their surrounding blanks (empty ones kept).
    std::vector<std::string> comma_list(const std::string &text)
    {
      std::vector<std::string> out;
      std::stringstream        in(text);
      for (std::string item; std::getline(in, item, ',');)
        {
          item.erase(0, item.find_first_not_of(" \t"));
          item.erase(item.find_last_not_of(" \t") + 1);
          out.push_back(item);
        }
      if (!text.empty() && text.back() == ',')
        out.emplace_back(); // getline drops a trailing empty entry
      return out;
    }
  } // namespace

  nlohmann::json run_fit(const ParameterSet &prm, RunContext &ctx)
  {
    const std::string table = prm.string("fit/table");
    if (table.empty())
      throw InputError("fit/table", "''", "allowed: the path of a campaign CSV (see mhbs fit --print-parameters)");
    std::vector<fit::CampaignRecord> records;
    for (const std::string &path : comma_list(table))
      {
        if (path.empty())
          throw InputError("fit/table", "'" + table + "'",
                           "allowed: comma-separated paths of campaign CSVs, none empty");
        const auto part = fit::read_campaign_table(prm.file_name("fit/table", path));
        records.insert(records.end(), part.begin(), part.end());
      }
    fit::MacroLawConstants   k = fit::read_law_constants(prm);
    std::vector<std::string> free;
    for (const std::string &name : comma_list(prm.string("fit/free")))
      if (!name.empty())
        free.push_back(name);
    const auto fits = fit::fit_laws(records, k, free);
    if (ctx.mpi_rank == 0)
      {
        write_file_atomically(ctx.output->file("surrogate.prm"), fit::surrogate_prm(k, fits, table));
        write_file_atomically(ctx.output->file("law_curves.csv"), fit::law_curves_csv(k, fits, records));
        if (!ctx.json)
          print_fits(fits, "fit");
      }
    return {{"table", table},
            {"records", records.size()},
            {"laws", fits_json(fits)},
            {"files", {"surrogate.prm", "law_curves.csv"}}};
  }
} // namespace mhbs::app
