// The verification wellbore of the deal.II tests: a Mohr–Coulomb (or elastic)
// cavity under an isotropic 5 MPa effective far field, drawn down to 1 MPa.
#pragma once

#include "macro/wellbore.h"

#include <string>

namespace mhbs::test
{
  inline macro::WellboreParameters cavity_problem(const std::string &model, unsigned refinements, unsigned degree)
  {
    macro::WellboreParameters p;
    p.material.model             = model;
    p.material.constants.E       = 100e6;
    p.material.constants.nu      = 0.3;
    p.material.constants.c       = 0.6e6;
    p.material.constants.phi_deg = 20.0;
    p.global_refinements         = refinements;
    p.fe_degree                  = degree;
    p.outer_boundary             = "exact"; // only discretisation error remains
    p.verbose                    = false;
    p.pore_pressure              = 10e6;
    p.sigma_H = p.sigma_h = 15e6; // effective 5 MPa
    p.mud_pressure        = 11e6; // effective 1 MPa at the wall
    return p;
  }
} // namespace mhbs::test
