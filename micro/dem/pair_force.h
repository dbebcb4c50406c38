// A pair's force as a vector, from what the pair list stores (fn, fs): the pair
// loop and every reader of pair forces (stress, unbalanced force, the parallel
// loop's cross pairs) go through these few inline functions, so the vector a
// reader gets is bit for bit the one the step added to the disks.
#pragma once

#include "micro/dem/system.h"

#include <cmath>
#include <cstdint>

namespace mhbs::micro::dem::detail
{
  /// The branch vector of pair k from the raw difference (dx, dy): the minimum
  /// image, subtracting the pair's cached lattice vector where the cell caches
  /// it (the same bits as rounding, see System::pair_images_0()).
  template <class Kernel>
  inline void pair_branch(const Kernel &cl, const std::int8_t *k0, const std::int8_t *k1, std::int64_t k, double &dx,
                          double &dy)
  {
    if constexpr (Kernel::cached_images)
      cl.shift(dx, dy, k0[k], k1[k]);
    else
      cl.branch(dx, dy);
  }

  /// Unit normal of a branch vector of length d (the one formula of every caller).
  inline void unit_normal(double dx, double dy, double d, double &nx, double &ny)
  {
    const double inv = 1.0 / d;
    nx = dx * inv, ny = dy * inv;
  }

  /// Force on b of a contact with normal force f and tangential force s.
  inline void contact_vector(double f, double s, double nx, double ny, double &gx, double &gy)
  {
    gx = f * nx - s * ny, gy = f * ny + s * nx;
  }

  /// Read-only view of the pairs' forces in the configuration of the last force
  /// computation: operator()(k, …) gives pair k's force on j (on i the opposite;
  /// torques −r_i fs, −r_j fs) and its branch vector l (i to j); false, with a
  /// zero force, when the disks do not touch.
  template <class Kernel>
  struct PairForceView
  {
    const double        *x, *y, *fn, *fs;
    const std::uint32_t *pi, *pj;
    const std::int8_t   *k0, *k1;
    Kernel               cl;

    bool operator()(std::int64_t k, double &gx, double &gy, double &lx, double &ly) const
    {
      const std::uint32_t a = pi[k], b = pj[k];
      lx = x[b] - x[a], ly = y[b] - y[a];
      pair_branch(cl, k0, k1, k, lx, ly);
      if (fn[k] == 0 && fs[k] == 0)
        {
          gx = gy = 0.0;
          return false;
        }
      double nx, ny;
      unit_normal(lx, ly, std::sqrt(lx * lx + ly * ly), nx, ny);
      contact_vector(fn[k], fs[k], nx, ny, gx, gy);
      return true;
    }
  };

  template <class Sys>
  auto pair_force_view(const Sys &sys)
  {
    using K = decltype(sys.cell.kernel());
    return PairForceView<K>{sys.particles.x.data(), sys.particles.y.data(), sys.pairs.fn.data(),
                            sys.pairs.fs.data(),    sys.pairs.i.data(),     sys.pairs.j.data(),
                            sys.pair_images_0(),    sys.pair_images_1(),    sys.cell.kernel()};
  }
} // namespace mhbs::micro::dem::detail
