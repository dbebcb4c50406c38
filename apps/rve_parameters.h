// Section `rve`: the periodic bonded DEM RVE of an FE² material point (model
// dem_rve). Its defaults are RveSpec's, which bench/rve_accuracy chose; the
// formation state (σw, T, ρ) and S_MH come from section `state`.
#pragma once

#include "apps/parameter_set.h"
#include "macro/material_factory.h"

namespace mhbs::app
{
  void declare_rve_parameters(ParameterSet &prm);
  /// Fills the dem_rve fields of `m` (rve, independent_realisations, refresh_tangent).
  void read_rve_parameters(const ParameterSet &prm, macro::MaterialSpec &m);
} // namespace mhbs::app
