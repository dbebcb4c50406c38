// Geometry of a hydrate bond between two disks (paper Fig 3 and the term inside Eq 6).
#pragma once

namespace mhbs::micro
{
  struct BondGeometry
  {
    double R_bar     = 0; ///< equivalent radius 2R1R2/(R1+R2) [m]
    double width     = 0; ///< B = β R̄ [m]
    double area      = 0; ///< A_b, hydrate area between the disks [m²]
    double thickness = 0; ///< t = A_b / B, mean thickness [m]
  };

  /// Equivalent radius R̄ = 2 R1 R2 / (R1 + R2).
  double equivalent_radius(double R1, double R2);

  /// Area between two disks of radius R̄ in contact over a width βR̄, plus the gap
  /// strip t0·βR̄:  A_b = R̄²[2β − β√(1−β²/4) − 2 arcsin(β/2)] + t0 β R̄.
  /// Valid for 0 < β < 2; t0 ≥ 0 is the gap at bonding (0 for touching pairs).
  double bond_area(double R_bar, double beta, double t0);

  /// All of the above for a pair (R1, R2) with gap t0 (negative gaps, i.e.
  /// overlapping pairs, are treated as touching: t0 = max(t0, 0)).
  BondGeometry bond_geometry(double R1, double R2, double beta, double t0);
} // namespace mhbs::micro
