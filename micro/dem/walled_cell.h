// The walled box: four rigid, frictionless, moving walls (the biaxial test's
// boundary), as the engine's boundary policy (see cell_common.h for the hooks).
#pragma once

#include "micro/dem/cell_common.h"
#include "micro/dem/particles.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mhbs::micro::dem
{
  enum WallId : int
  {
    wall_left   = 0,
    wall_right  = 1,
    wall_bottom = 2,
    wall_top    = 3
  };

  /// Four rigid, frictionless walls: x = pos[left], x = pos[right], y = pos[bottom],
  /// y = pos[top]; each moves with its prescribed velocity.
  struct Walls
  {
    std::array<double, 4> pos{};
    std::array<double, 4> vel{};
    std::array<double, 4> force{}; ///< compressive normal force on each wall [N/m]
    std::array<int, 4>    contacts{};
    double                kn = 1.0e9; ///< wall–disk normal stiffness [N/m²]
    double                width() const { return pos[wall_right] - pos[wall_left]; }
    double                height() const { return pos[wall_top] - pos[wall_bottom]; }
    /// From the wall forces: σxx = (F_left + F_right)/(2H), σyy = (F_bottom + F_top)/(2W).
    Stress stress() const
    {
      return {(force[wall_left] + force[wall_right]) / (2 * height()),
              (force[wall_bottom] + force[wall_top]) / (2 * width()), 0.0};
    }
  };

  /// A box bounded by four walls: the branch vector is the plain difference.
  struct WalledCell
  {
    Walls walls;

    /// What the neighbour search remembers of the boundary at the last rebuild.
    struct Reference
    {
      std::array<double, 4> walls{};
    };
    Reference ref;
    /// Particles that may touch each wall before the next rebuild (ascending).
    std::array<std::vector<std::uint32_t>, 4> near_wall;
    /// Their wall forces of the last step (0: not touching), see boundary_forces_range().
    std::array<std::vector<double>, 4> near_force;

    /// The part of the cell the contact kernels need (nothing for walls).
    struct Kernel
    {
      static constexpr bool cached_images = false;
      void                  image(double, double, std::int8_t &k0, std::int8_t &k1) const { k0 = k1 = 0; }
      void                  shift(double &, double &, double, double) const {}
      void                  branch(double &, double &) const {}
      void                  image_velocity(double, double, double &, double &) const {}
      double                spun(double omega) const { return omega; }
      void                  midpoint(double xa, double ya, double xb, double yb, double &cx, double &cy) const
      {
        cx = 0.5 * (xa + xb), cy = 0.5 * (ya + yb);
      }
    };
    Kernel kernel() const { return {}; }

    /// Turns the raw difference (xj − xi, yj − yi) into the branch vector.
    void branch(double &, double &) const {}
    /// Mean spin added to every particle's stored angular velocity (none).
    double spin() const { return 0.0; }

    void wrap(Particles &) const {}
    void check_reach(double) const {}
    void save_reference() { ref.walls = walls.pos; }
    void build_boundary_lists(const Particles &p, const std::vector<double> &x_ref, const std::vector<double> &y_ref,
                              double skin)
    {
      for (auto &l : near_wall)
        l.clear();
      const std::array<double, 4> &w = ref.walls;
      for (std::size_t k = 0; k < p.size(); ++k)
        {
          const double reach = p.r[k] + skin;
          const auto   u     = static_cast<std::uint32_t>(k);
          const double x = x_ref[k], y = y_ref[k];
          if (x - w[wall_left] < reach)
            near_wall[wall_left].push_back(u);
          if (w[wall_right] - x < reach)
            near_wall[wall_right].push_back(u);
          if (y - w[wall_bottom] < reach)
            near_wall[wall_bottom].push_back(u);
          if (w[wall_top] - y < reach)
            near_wall[wall_top].push_back(u);
        }
      for (int k = 0; k < 4; ++k)
        near_force[k].assign(near_wall[k].size(), 0.0);
    }

    /// First half kick (`kick(k)`, damped with the current velocity's sign) and
    /// drift, fused; the walls move with walls.vel. Returns the largest squared
    /// displacement since the last rebuild relative to the walls' affine map
    /// (see begin_drift()).
    template <class Kick>
    double drift(const DriftArrays &a, const Kick &kick, double dt)
    {
      return detail::kick_and_drift(a, kick, begin_drift(a, dt));
    }
    /// The box's affine map since the last rebuild, x ↦ w_left + (x − w_left,ref) s_x
    /// (and likewise y): the motion the walls impose on a homogeneously deformed sample.
    void affine_map(double &x0, double &x0_ref, double &sx, double &y0, double &y0_ref, double &sy) const
    {
      x0 = walls.pos[wall_left], x0_ref = ref.walls[wall_left];
      y0 = walls.pos[wall_bottom], y0_ref = ref.walls[wall_bottom];
      const double wx = ref.walls[wall_right] - ref.walls[wall_left], wy = ref.walls[wall_top] - ref.walls[wall_bottom];
      sx = wx > 0 ? walls.width() / wx : 1.0; // walls left at 0 (a box without walls): no map
      sy = wy > 0 ? walls.height() / wy : 1.0;
    }
    /// The boundary's part of a drift (the walls move; the disks do not see them
    /// during it) and the per-particle move, returning its squared displacement
    /// since the last rebuild against the walls' affine map: what drift() and the
    /// one-region parallel step share. Measured against the affine map, not
    /// absolutely: under a biaxial strain rate the walls of a 50 000-disk box
    /// move 5× faster than those of a 2 000-disk one, while neighbours approach
    /// each other at the same rate.
    auto begin_drift(const DriftArrays &a, double dt)
    {
      for (int w = 0; w < 4; ++w)
        walls.pos[w] += dt * walls.vel[w];
      double x0, x0r, sx, y0, y0r, sy;
      affine_map(x0, x0r, sx, y0, y0r, sy);
      return [x = a.x, y = a.y, th = a.th, vx = a.vx, vy = a.vy, om = a.om, xr = a.xr, yr = a.yr, dt, x0, x0r, sx, y0,
              y0r, sy](std::int64_t k) {
        x[k] += dt * vx[k];
        y[k] += dt * vy[k];
        th[k] += dt * om[k];
        const double dx = x[k] - (x0 + (xr[k] - x0r) * sx), dy = y[k] - (y0 + (yr[k] - y0r) * sy);
        return dx * dx + dy * dy;
      };
    }
    /// Rebuild when two disks, or a disk and a wall, may have come closer by a
    /// skin since the last rebuild. With S = diag(s_x, s_y) the affine map and d
    /// the largest displacement against it, a pair beyond r_i + r_j + skin at the
    /// rebuild is still beyond r_i + r_j while 2 d + |S − I| · reach ≤ skin
    /// (|S d0| ≥ (1 − |S − I|) |d0|); a disk's gap to a wall, which moves with the
    /// map, shrinks by at most d + |S − I| (r + skin), covered by the same bound.
    bool needs_rebuild(double moved2, double reach, double skin) const
    {
      double x0, x0r, sx, y0, y0r, sy;
      affine_map(x0, x0r, sx, y0, y0r, sy);
      const double strain = std::sqrt((sx - 1) * (sx - 1) + (sy - 1) * (sy - 1));
      return !(2 * std::sqrt(moved2) + strain * reach <= skin); // NaN: rebuild
    }

    /// Frictionless linear springs on the near-wall particles; adds to (Fx, Fy)
    /// and sets walls.force and walls.contacts.
    void boundary_forces(const Particles &p, double *Fx, double *Fy)
    {
      boundary_forces_range(p, Fx, Fy, 0, static_cast<std::uint32_t>(p.size()));
      sum_boundary_forces();
    }
    /// The wall forces on the particles [lo, hi) only (each thread of the
    /// parallel step its own range, no barrier): the same additions to (Fx, Fy)
    /// in the same wall order as boundary_forces(); each contact's force is
    /// kept for sum_boundary_forces().
    void boundary_forces_range(const Particles &p, double *Fx, double *Fy, std::uint32_t lo, std::uint32_t hi)
    {
      const double *x = p.x.data(), *y = p.y.data(), *r = p.r.data();
      for (int w = 0; w < 4; ++w)
        {
          const std::vector<std::uint32_t> &near  = near_wall[w];
          std::vector<double>              &kept  = near_force[w]; // sized with the lists
          const double                      wp    = walls.pos[w];
          const auto                        first = std::lower_bound(near.begin(), near.end(), lo) - near.begin();
          for (auto s = first; s < static_cast<std::ptrdiff_t>(near.size()) && near[s] < hi; ++s)
            {
              const std::uint32_t k = near[s];
              double              ov;
              switch (w)
                {
                  case wall_left:
                    ov = r[k] - (x[k] - wp);
                    break;
                  case wall_right:
                    ov = r[k] - (wp - x[k]);
                    break;
                  case wall_bottom:
                    ov = r[k] - (y[k] - wp);
                    break;
                  default:
                    ov = r[k] - (wp - y[k]);
                    break;
                }
              if (ov <= 0)
                {
                  kept[s] = 0.0;
                  continue;
                }
              const double f = walls.kn * ov;
              kept[s]        = f;
              switch (w)
                {
                  case wall_left:
                    Fx[k] += f;
                    break;
                  case wall_right:
                    Fx[k] -= f;
                    break;
                  case wall_bottom:
                    Fy[k] += f;
                    break;
                  default:
                    Fy[k] -= f;
                    break;
                }
            }
        }
    }
    /// walls.force and walls.contacts from the kept contact forces, summed in
    /// list order (the same bits for any split into ranges).
    void sum_boundary_forces()
    {
      for (int w = 0; w < 4; ++w)
        {
          double F  = 0;
          int    nc = 0;
          for (const double f : near_force[w])
            if (f > 0)
              F += f, ++nc;
          walls.force[w]    = F;
          walls.contacts[w] = nc;
        }
    }
    /// Two walls at a corner disk (time step).
    double boundary_stiffness() const { return 2 * walls.kn; }
    double area() const { return walls.width() * walls.height(); }
    /// Wall contacts of the Love–Weber sum: force on the particle ⊗ (centre − contact point).
    void boundary_stress_term(const Particles &p, double &sxx, double &syy) const
    {
      for (std::size_t k = 0; k < p.size(); ++k)
        {
          const double ol  = p.r[k] - (p.x[k] - walls.pos[wall_left]);
          const double orr = p.r[k] - (walls.pos[wall_right] - p.x[k]);
          const double ob  = p.r[k] - (p.y[k] - walls.pos[wall_bottom]);
          const double ot  = p.r[k] - (walls.pos[wall_top] - p.y[k]);
          if (ol > 0)
            sxx += walls.kn * ol * (p.r[k] - ol);
          if (orr > 0)
            sxx += walls.kn * orr * (p.r[k] - orr);
          if (ob > 0)
            syy += walls.kn * ob * (p.r[k] - ob);
          if (ot > 0)
            syy += walls.kn * ot * (p.r[k] - ot);
        }
    }
  };
} // namespace mhbs::micro::dem
