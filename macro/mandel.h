// Mandel notation, in one place: symmetric 3×3 tensors as 6-vectors (xx, yy, zz,
// √2·yz, √2·xz, √2·xy), so that tensor inner products are dot products and
// 4th-order tangents are 6×6 matrices. Also the in-plane (plane-strain) subset,
// the polar components around the wellbore, and the hand-over to micro/'s
// compression-positive 2×2 tensors. No deal.II.
#pragma once

#include "macro/analytic_solutions.h"
#include "macro/material_point.h"

#include <Eigen/Dense>

#include <cmath>

namespace mhbs::macro
{
  constexpr double sqrt2 = 1.41421356237309504880;

  /// In-plane Mandel components of a 2D field: xx, yy, √2·xy.
  constexpr int plane_index[3] = {0, 1, 5};

  inline Eigen::Matrix3d to_matrix(const Mandel6 &v)
  {
    Eigen::Matrix3d t;
    t(0, 0) = v[0], t(1, 1) = v[1], t(2, 2) = v[2];
    t(1, 2) = t(2, 1) = v[3] / sqrt2;
    t(0, 2) = t(2, 0) = v[4] / sqrt2;
    t(0, 1) = t(1, 0) = v[5] / sqrt2;
    return t;
  }

  /// Mandel vector of e⊗e.
  inline Mandel6 dyad(const Eigen::Vector3d &e)
  {
    Mandel6 v;
    v << e[0] * e[0], e[1] * e[1], e[2] * e[2], sqrt2 * e[1] * e[2], sqrt2 * e[0] * e[2], sqrt2 * e[0] * e[1];
    return v;
  }

  /// Mandel vector of (a⊗b + b⊗a)/√2 (unit norm for orthonormal a, b).
  inline Mandel6 sym_dyad(const Eigen::Vector3d &a, const Eigen::Vector3d &b)
  {
    Mandel6 v;
    v << sqrt2 * a[0] * b[0], sqrt2 * a[1] * b[1], sqrt2 * a[2] * b[2], a[1] * b[2] + a[2] * b[1],
        a[0] * b[2] + a[2] * b[0], a[0] * b[1] + a[1] * b[0];
    return v;
  }

  /// Polar components (compression positive) of a tension-positive Mandel stress at angle θ.
  inline PolarSolution polar_compression(const Mandel6 &s, double theta)
  {
    const double  c = std::cos(theta), sn = std::sin(theta), sxy = s[5] / sqrt2;
    PolarSolution p;
    p.sigma_r     = -(s[0] * c * c + s[1] * sn * sn + 2 * sxy * sn * c);
    p.sigma_theta = -(s[0] * sn * sn + s[1] * c * c - 2 * sxy * sn * c);
    p.tau_r_theta = -((s[1] - s[0]) * sn * c + sxy * (c * c - sn * sn));
    p.sigma_z     = -s[2];
    return p;
  }

  /// The in-plane part of a tension-positive Mandel tensor as micro/'s
  /// compression-positive 2×2 tensor (micro/ works in compression).
  inline Eigen::Matrix2d to_compression_2d(const Mandel6 &e)
  {
    Eigen::Matrix2d m;
    m << -e[0], -e[5] / sqrt2, -e[5] / sqrt2, -e[1];
    return m;
  }
} // namespace mhbs::macro
