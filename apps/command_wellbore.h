#pragma once

#include "apps/command.h"
#include "macro/wellbore.h"

namespace mhbs::app
{
  void declare_wellbore(ParameterSet &prm);
  /// The wellbore parameters as the solver sees them (the material read by the
  /// registry: macro::parse_material_parameters()); `material_info` receives the
  /// summary's material object.
  macro::WellboreParameters read_wellbore(const ParameterSet &prm, nlohmann::json *material_info);
  nlohmann::json            run_wellbore_command(const ParameterSet &prm, RunContext &ctx);
  /// Where the results leave the model's validity (small strain, uniform pore
  /// pressure) and where the closed form does not apply, one line each; clears
  /// r.reference.available in the latter case, so no reference errors are reported.
  std::vector<std::string> validity_warnings(const macro::WellboreParameters &p, macro::WellboreResult &r);
  /// Prints each warning as "mhbs: warning: ..." on stderr (rank 0).
  void print_warnings(const std::vector<std::string> &warnings, const RunContext &ctx);
  /// summary.json of one wellbore run.
  nlohmann::json wellbore_summary(const macro::WellboreParameters &p, const macro::WellboreResult &r);
  /// Of the Gauss-point updates, the share a DEM RVE answered (0 without updates).
  double dem_update_fraction(const macro::WellboreResult &r);
  /// The DEM points' intact-bond fractions (prepared and final, mean and least); null without DEM points.
  nlohmann::json intact_bond_fractions(const macro::WellboreResult &r);
  /// The limit point of a closure-controlled path (collapse pressure), or null.
  nlohmann::json limit_point(const macro::WellboreResult &r);
} // namespace mhbs::app
