#include "macro/material_factory.h"

#include "macro/linear_elastic.h"
#include "macro/mohr_coulomb.h"
#include "micro/input_error.h"

#include <cstring>

namespace mhbs::macro
{
  std::unique_ptr<MaterialPoint> make_material_point(const MaterialSpec &spec,
                                                     const Mandel6      &initial_stress,
                                                     double              cell_size)
  {
    if (spec.model == "elastic")
      return std::make_unique<LinearElasticPoint>(spec.E, spec.nu, initial_stress);
    if (spec.model == "mohr_coulomb")
      {
        MohrCoulombMaterial m;
        m.E                 = spec.E;
        m.nu                = spec.nu;
        m.c                 = spec.c;
        m.phi_deg           = spec.phi;
        m.psi_deg           = spec.psi;
        m.c_residual        = spec.c_residual;
        m.softening_modulus = spec.softening_modulus;
        if (spec.softening_length > 0 && cell_size > 0)
          m.softening_modulus *= spec.softening_length / cell_size;
        m.apex_stiffness_fraction = spec.apex_stiffness_fraction;
        return std::make_unique<MohrCoulombPoint>(m, initial_stress);
      }
    throw InputError("material/model", spec.model, "allowed: elastic|mohr_coulomb");
  }

  int model_id(const char *name)
  {
    if (!std::strcmp(name, "elastic"))
      return 0;
    if (!std::strcmp(name, "mohr_coulomb"))
      return 1;
    if (!std::strcmp(name, "dem_rve"))
      return 2;
    return -1;
  }
} // namespace mhbs::macro
