// Section `rve`: the periodic bonded DEM RVE of an FE² material point (model
// dem_rve). Its defaults are RveSpec's, which bench/rve_accuracy chose; the
// formation state (σw, T, ρ) and S_MH come from section `state`.
#pragma once

#include "macro/material_factory.h"
#include "micro/parameter_set.h"

namespace mhbs::macro
{
  void declare_rve_parameters(ParameterSet &prm);
  /// The choice names of rve/tangent and rve/newton_path.
  const char *tangent_refresh_name(macro::TangentRefresh t);
  const char *newton_path_name(macro::NewtonPath p);
  /// rve/tangent, rve/newton_path and rve/max_strain_increment (declared with
  /// DemRveSettings{} as their defaults).
  macro::DemRveSettings read_dem_rve_settings(const ParameterSet &prm);
  /// Fills the dem_rve fields of `m` (rve, independent_realisations, dem_rve).
  void read_rve_parameters(const ParameterSet &prm, macro::MaterialSpec &m);
} // namespace mhbs::macro
