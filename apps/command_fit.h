#pragma once

#include "apps/command.h"
#include "fit/law_fits.h"

namespace mhbs::app
{
  void           declare_fit(ParameterSet &prm);
  nlohmann::json run_fit(const ParameterSet &prm, RunContext &ctx);
  /// The fits as summary JSON: per law its constants, standard errors, R², RMSE and
  /// the statistics against the seed scatter.
  nlohmann::json fits_json(const std::vector<fit::LawFit> &fits);
  /// One line per fit on stderr, "<who>: <law> (...): R^2 = ..., R^2 of the means ...".
  void print_fits(const std::vector<fit::LawFit> &fits, const std::string &who);
} // namespace mhbs::app
