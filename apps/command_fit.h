#pragma once

#include "apps/command.h"
#include "fit/law_fits.h"

namespace mhbs::app
{
  void           declare_fit(ParameterSet &prm);
  nlohmann::json run_fit(const ParameterSet &prm, RunContext &ctx);
  /// The fits as summary JSON: per law its constants, standard errors, R², RMSE.
  nlohmann::json fits_json(const std::vector<fit::LawFit> &fits);
} // namespace mhbs::app
