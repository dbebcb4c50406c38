#include "micro/bond_geometry.h"

#include <algorithm>
#include <cmath>

namespace mhbs::micro
{
  double equivalent_radius(double R1, double R2) { return 2.0 * R1 * R2 / (R1 + R2); }

  double bond_area(double R_bar, double beta, double t0)
  {
    const double lens = 2.0 * beta - beta * std::sqrt(1.0 - 0.25 * beta * beta) - 2.0 * std::asin(0.5 * beta);
    return R_bar * R_bar * lens + t0 * beta * R_bar;
  }

  BondGeometry bond_geometry(double R1, double R2, double beta, double t0)
  {
    BondGeometry g;
    g.R_bar     = equivalent_radius(R1, R2);
    g.width     = beta * g.R_bar;
    g.area      = bond_area(g.R_bar, beta, std::max(t0, 0.0));
    g.thickness = g.area / g.width;
    return g;
  }
} // namespace mhbs::micro
