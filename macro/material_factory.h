// Which constitutive model a Gauss point gets, and its constants. The FE code asks
// the factory for a MaterialPoint and never looks inside it.
#pragma once

#include "macro/material_point.h"

#include <memory>
#include <string>

namespace mhbs::macro
{
  struct MaterialSpec
  {
    std::string model = "mohr_coulomb"; ///< elastic | mohr_coulomb
    double      E     = 100e6;          ///< [Pa]
    double      nu    = 0.3;
    double      c     = 0.6e6;          ///< cohesion [Pa]
    double      phi   = 20.0;           ///< friction angle [deg]
    double      psi   = 0.0;            ///< dilatancy angle [deg]
    double      c_residual        = 0.0; ///< residual cohesion for softening [Pa]
    double      softening_modulus = 0.0; ///< dc/dεp (≤ 0; 0: perfectly plastic) [Pa]
    /// Mesh regularisation of softening: softening_modulus holds for cells of this
    /// size and is scaled by l/h in a cell of size h, so that the energy dissipated
    /// in a localisation band of one cell width does not depend on the mesh
    /// (0: no scaling).
    double      softening_length = 0.0; ///< [m]
    /// Fraction of the elastic stiffness kept in the apex tangent (whose exact value
    /// is 0): keeps the global matrix regular when points reach the apex.
    double      apex_stiffness_fraction = 1e-6;
  };

  /// A new material point in the in-situ state `initial_stress` (tension positive).
  /// `cell_size` is the size h of the cell holding the point (for the softening
  /// regularisation).
  std::unique_ptr<MaterialPoint> make_material_point(const MaterialSpec &spec,
                                                     const Mandel6      &initial_stress,
                                                     double              cell_size = 0.0);

  /// Numeric id of a model name for VTU output (elastic 0, mohr_coulomb 1, dem_rve 2).
  int model_id(const char *model_name);
} // namespace mhbs::macro
