// Velocity Verlet with PFC local non-viscous damping: a damped half kick fused
// with the drift (the cell policy's drift(): walls or the periodic cell's affine
// field), a rebuild when the policy's skin criterion says so, the forces, the
// second damped half kick.
#include "micro/dem/system.h"
#include "micro/interrupt.h"

#include <cmath>

namespace mhbs::micro::dem
{
  namespace
  {
    /// PFC local damping: F − α|F| sign(v), written branch-free (vectorizes).
    inline double damped(double F, double v, double a)
    {
      const double d = std::copysign(a * std::abs(F), v);
      return F - (v != 0 ? d : 0.0);
    }

    /// Damped half kick of one particle, v += h F_damped / m (and ω likewise).
    struct HalfKick
    {
      double       *vx, *vy, *om;
      const double *fx, *fy, *tq, *im, *ii;
      double        a, h;
      explicit HalfKick(Particles &p, double damping, double half_dt)
        : vx(p.vx.data())
        , vy(p.vy.data())
        , om(p.omega.data())
        , fx(p.fx.data())
        , fy(p.fy.data())
        , tq(p.torque.data())
        , im(p.inv_mass.data())
        , ii(p.inv_inertia.data())
        , a(damping)
        , h(half_dt)
      {}
      void operator()(std::size_t k) const
      {
        vx[k] += h * damped(fx[k], vx[k], a) * im[k];
        vy[k] += h * damped(fy[k], vy[k], a) * im[k];
        om[k] += h * damped(tq[k], om[k], a) * ii[k];
      }
    };
  } // namespace

  template <class Cell>
  void System<Cell>::kick(double half_dt)
  {
    const HalfKick     kick_k(particles, damping, half_dt);
    const std::int64_t parallel_min = parallel_min_items;
    const std::int64_t n            = static_cast<std::int64_t>(particles.size());
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1 && n >= parallel_min)
    for (std::int64_t k = 0; k < n; ++k)
      kick_k(k);
  }

  template <class Cell>
  void System<Cell>::step()
  {
    throw_if_interrupted(); // a consistent state: between two steps
    if (x_ref_.size() != particles.size())
      refresh();
    const HalfKick     kick_k(particles, damping, 0.5 * dt);
    const std::int64_t n        = static_cast<std::int64_t>(particles.size());
    const bool         parallel = threads > 1 && n >= parallel_min_items;
    // First half kick and drift, fused; the largest displacement since the last
    // rebuild comes out of the same pass.
    Particles        &p = particles;
    const DriftArrays a{p.x.data(),    p.y.data(),    p.theta.data(), p.vx.data(), p.vy.data(), p.omega.data(),
                        x_ref_.data(), y_ref_.data(), p.size(),       parallel,    threads};
    const double      moved2 = cell.drift(a, kick_k, dt);
    time += dt;
    ++steps;
    if (cell.needs_rebuild(moved2, reach_, skin))
      rebuild_neighbours();
    compute_forces(dt);
    kick(0.5 * dt);
  }

  template <class Cell>
  void System<Cell>::run(std::uint64_t n)
  {
    for (std::uint64_t k = 0; k < n; ++k)
      step();
  }

#define MHBS_INSTANTIATE(Cell)              \
  template void System<Cell>::kick(double); \
  template void System<Cell>::step();       \
  template void System<Cell>::run(std::uint64_t);
  MHBS_INSTANTIATE(WalledCell)
  MHBS_INSTANTIATE(PeriodicCell)
#undef MHBS_INSTANTIATE
} // namespace mhbs::micro::dem
