// The boundary kind as a compile-time policy of the engine.
//
// The force and neighbour kernels ask the cell's kernel() for the branch vector
// between two particle centres (minimum image), the relative velocity correction
// of that image and the spin added to a stored angular velocity, and never look
// at coordinates otherwise, so the walled box and the periodic deforming cell
// (SPEC §6) share the same templated kernels — no virtual call per contact.
//
// Everything else that depends on the boundary is a hook of the policy, so that
// System<Cell> holds no branch on the boundary kind:
//   wrap(particles)              positions into the cell at a rebuild (walls: none)
//   check_reach(h)               the minimum image is exact for this reach (throws)
//   save_reference()             the boundary at the last rebuild
//   build_boundary_lists(...)    particles that may touch a wall before the next rebuild
//   drift(...)                   first half kick + drift of the particles, the boundary moves
//   needs_rebuild(...)           the skin criterion including the boundary's motion
//   boundary_forces(...)         wall–disk forces (periodic: none)
//   boundary_stiffness()         the stiffness a disk may see from the boundary (time step)
//   area()                       the area of the stress average
//   boundary_stress_term(...)    the walls' Love–Weber term (periodic: none)
//   midpoint(...)                the centre of a bond (through the image if periodic)
#pragma once

#include "micro/dem/particles.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace mhbs::micro::dem
{
  /// Symmetric 2D stress, compression positive [Pa].
  struct Stress
  {
    double xx = 0, yy = 0, xy = 0;
  };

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

  /// What a cell's drift() moves: the particle arrays, the neighbour reference
  /// positions, and the loop's threading.
  struct DriftArrays
  {
    double       *x, *y, *th;
    const double *vx, *vy, *om, *xr, *yr;
    std::size_t   n;
    bool          parallel;
    int           threads;
  };

  namespace detail
  {
    /// The fused first half kick and drift of the cells' drift(): kick(k), then
    /// move(k) advances particle k and returns its squared displacement against
    /// the neighbour reference; returns the largest.
    template <class Kick, class Move>
    double kick_and_drift(const DriftArrays &a, const Kick &kick, const Move &move)
    {
      double             moved2  = 0;
      const std::int64_t nn      = static_cast<std::int64_t>(a.n);
      const int          threads = a.threads;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : moved2) if (a.parallel)
      for (std::int64_t k = 0; k < nn; ++k)
        {
          kick(k);
          moved2 = std::max(moved2, move(k));
        }
      return moved2;
    }
  } // namespace detail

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
    /// Particles that may touch each wall before the next rebuild.
    std::array<std::vector<std::uint32_t>, 4> near_wall;

    /// The part of the cell the contact kernels need (nothing for walls).
    struct Kernel
    {
      void   branch(double &, double &) const {}
      void   image_velocity(double, double, double &, double &) const {}
      double spun(double omega) const { return omega; }
      void   midpoint(double xa, double ya, double xb, double yb, double &cx, double &cy) const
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
    }

    /// First half kick (`kick(k)`, damped with the current velocity's sign) and
    /// drift, fused; the walls move with walls.vel. Returns the largest squared
    /// displacement since the last rebuild.
    template <class Kick>
    double drift(const DriftArrays &a, const Kick &kick, double dt)
    {
      double *const x = a.x, *const y = a.y, *const th = a.th;
      const double *const vx = a.vx, *const vy = a.vy, *const om = a.om, *const xr = a.xr, *const yr = a.yr;
      const double moved2 = detail::kick_and_drift(a, kick, [&](std::int64_t k) {
        x[k] += dt * vx[k];
        y[k] += dt * vy[k];
        th[k] += dt * om[k];
        const double dx = x[k] - xr[k], dy = y[k] - yr[k];
        return dx * dx + dy * dy;
      });
      for (int w = 0; w < 4; ++w)
        walls.pos[w] += dt * walls.vel[w];
      return moved2;
    }
    /// A disk or a wall has moved more than half the skin since the last rebuild.
    bool needs_rebuild(double moved2, double /*reach*/, double skin) const
    {
      bool rebuild = moved2 > 0.25 * skin * skin;
      for (int w = 0; w < 4; ++w)
        rebuild = rebuild || std::abs(walls.pos[w] - ref.walls[w]) > 0.5 * skin;
      return rebuild;
    }

    /// Frictionless linear springs on the near-wall particles; adds to (Fx, Fy)
    /// and sets walls.force and walls.contacts.
    void boundary_forces(const Particles &p, double *Fx, double *Fy)
    {
      const double *x = p.x.data(), *y = p.y.data(), *r = p.r.data();
      for (int w = 0; w < 4; ++w)
        {
          double       F  = 0;
          int          nc = 0;
          const double wp = walls.pos[w];
          for (const std::uint32_t k : near_wall[w])
            {
              double ov;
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
                continue;
              const double f = walls.kn * ov;
              F += f, ++nc;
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

  /// A periodic parallelogram cell: H = [a1 a2] (columns = cell vectors, origin
  /// at 0), deforming with the imposed velocity gradient L (Ḣ = L H).
  ///
  /// Kinematics (documented choice): the engine stores FLUCTUATING velocities v'
  /// and spins ω' about the affine field; a particle moves with v' + L x and turns
  /// with ω' + w, w = (L21 − L12)/2 the mean spin. The relative velocity of an
  /// image pair is then Δv' + L·l (l the branch vector), equal to the total-
  /// velocity form Δv + L·(image shift). Damping acts on v', so an affine motion
  /// is not damped: a dilute gas deformed affinely keeps v' = 0 and no stress, a
  /// rigid rotation spins every disk with w and leaves contacts unloaded.
  ///
  /// Minimum image in fractional coordinates s = H⁻¹ d, s −= round(s) — the
  /// Lees–Edwards images of a sheared cell; exact while the interaction reach is
  /// below half of each perpendicular cell width (checked at every rebuild).
  struct PeriodicCell
  {
    double H[2][2]    = {{1, 0}, {0, 1}}; ///< cell matrix, H[row][col] [m]
    double Hinv[2][2] = {{1, 0}, {0, 1}};
    double L[2][2]    = {{0, 0}, {0, 0}}; ///< imposed velocity gradient [1/s], tension positive

    /// What the neighbour search remembers of the cell at the last rebuild.
    struct Reference
    {
      double H_inv[2][2] = {{1, 0}, {0, 1}};
    };
    Reference ref;

    /// The kernels use a copy of the (small, plain) cell itself.
    PeriodicCell kernel() const { return *this; }

    void set_cell(double h00, double h01, double h10, double h11)
    {
      H[0][0] = h00, H[0][1] = h01, H[1][0] = h10, H[1][1] = h11;
      update_inverse();
    }
    void update_inverse()
    {
      const double det = area();
      Hinv[0][0] = H[1][1] / det, Hinv[0][1] = -H[0][1] / det;
      Hinv[1][0] = -H[1][0] / det, Hinv[1][1] = H[0][0] / det;
    }
    double area() const { return H[0][0] * H[1][1] - H[0][1] * H[1][0]; }
    /// Distance between the opposite sides parallel to cell vector `c` (0 or 1).
    double width_across(int c) const { return area() / std::hypot(H[0][c], H[1][c]); }
    double spin() const { return 0.5 * (L[1][0] - L[0][1]); }
    /// A stored (fluctuating) angular velocity plus the mean spin.
    double spun(double omega) const { return omega + spin(); }

    void fractional(double x, double y, double &s0, double &s1) const
    {
      s0 = Hinv[0][0] * x + Hinv[0][1] * y;
      s1 = Hinv[1][0] * x + Hinv[1][1] * y;
    }
    /// Minimum image of a raw difference.
    void branch(double &dx, double &dy) const
    {
      reduce(dx, dy, [](double s) { return round_nearest(s); });
    }
    /// std::nearbyint in the default rounding mode (to nearest, ties to even),
    /// inline: adding and removing 1.5·2⁵² rounds |s| < 2⁵¹ exactly like it
    /// (a -0.0 comes out as +0.0, which reduce() treats alike). Without SSE4.1
    /// std::nearbyint is a library call per pair.
    static double round_nearest(double s)
    {
      constexpr double magic = 6755399441055744.0; // 1.5 × 2⁵²
      return std::abs(s) < 2251799813685248.0 ? (s + magic) - magic : std::nearbyint(s);
    }
    /// Adds L·l to the relative fluctuating velocity (see above).
    void image_velocity(double lx, double ly, double &dvx, double &dvy) const
    {
      dvx += L[0][0] * lx + L[0][1] * ly;
      dvy += L[1][0] * lx + L[1][1] * ly;
    }
    /// The bond centre: halfway along the minimum-image branch vector from a.
    void midpoint(double xa, double ya, double xb, double yb, double &cx, double &cy) const
    {
      double dx = xb - xa, dy = yb - ya;
      branch(dx, dy);
      cx = xa + 0.5 * dx, cy = ya + 0.5 * dy;
    }
    /// Maps a position into the cell (fractional coordinates in [0, 1)).
    void wrap(double &x, double &y) const
    {
      reduce(x, y, [](double s) { return std::floor(s); });
    }
    void wrap(Particles &p) const
    {
      for (std::size_t k = 0; k < p.size(); ++k)
        wrap(p.x[k], p.y[k]);
    }
    /// Subtracts the lattice vector H k, k = round_fn(H⁻¹ (x, y)).
    template <class Round>
    void reduce(double &x, double &y, Round round_fn) const
    {
      double s0, s1;
      fractional(x, y, s0, s1);
      const double k0 = round_fn(s0), k1 = round_fn(s1);
      if (k0 != 0 || k1 != 0)
        {
          x -= H[0][0] * k0 + H[0][1] * k1;
          y -= H[1][0] * k0 + H[1][1] * k1;
        }
    }
    /// One explicit step of Ḣ = L H (the same map the particles' affine drift uses).
    void advance(double dt)
    {
      double n[2][2];
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          n[i][j] = H[i][j] + dt * (L[i][0] * H[0][j] + L[i][1] * H[1][j]);
      set_cell(n[0][0], n[0][1], n[1][0], n[1][1]);
    }

    /// The minimum image is exact while twice the reach fits in both widths.
    void check_reach(double h) const
    {
      if (!(2 * h < std::min(width_across(1), width_across(0))))
        throw std::runtime_error("periodic cell narrower than twice the interaction reach");
    }
    void save_reference()
    {
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          ref.H_inv[a][b] = Hinv[a][b];
    }
    void build_boundary_lists(const Particles &, const std::vector<double> &, const std::vector<double> &, double) {}

    /// The affine map since the last rebuild, M = H H_ref⁻¹.
    void affine_map(double M[2][2]) const
    {
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          M[a][b] = H[a][0] * ref.H_inv[0][b] + H[a][1] * ref.H_inv[1][b];
    }
    /// First half kick and drift with v' + L x, fused; the cell follows Ḣ = L H
    /// with the same map, so a particle's displacement relative to the affine
    /// map M = H H_ref⁻¹ is what moves it against its neighbours. Returns the
    /// largest squared such displacement.
    template <class Kick>
    double drift(const DriftArrays &a, const Kick &kick, double dt)
    {
      double *const x = a.x, *const y = a.y, *const th = a.th;
      const double *const vx = a.vx, *const vy = a.vy, *const om = a.om, *const xr = a.xr, *const yr = a.yr;
      const double L00 = L[0][0], L01 = L[0][1], L10 = L[1][0], L11 = L[1][1];
      const double sp = spin();
      advance(dt);
      double M[2][2];
      affine_map(M);
      return detail::kick_and_drift(a, kick, [&](std::int64_t k) {
        const double x0 = x[k], y0 = y[k];
        x[k] += dt * (vx[k] + L00 * x0 + L01 * y0);
        y[k] += dt * (vy[k] + L10 * x0 + L11 * y0);
        th[k] += dt * (om[k] + sp);
        const double dx = x[k] - (M[0][0] * xr[k] + M[0][1] * yr[k]);
        const double dy = y[k] - (M[1][0] * xr[k] + M[1][1] * yr[k]);
        return dx * dx + dy * dy;
      });
    }
    /// Two disks approach by at most 2 max|d| + |M − I| · reach before the next rebuild.
    bool needs_rebuild(double moved2, double reach, double skin) const
    {
      double M[2][2];
      affine_map(M);
      const double strain = std::sqrt((M[0][0] - 1) * (M[0][0] - 1) + M[0][1] * M[0][1] + M[1][0] * M[1][0] +
                                      (M[1][1] - 1) * (M[1][1] - 1));
      return 2 * std::sqrt(moved2) + strain * reach > skin;
    }

    void   boundary_forces(const Particles &, double *, double *) {}
    double boundary_stiffness() const { return 0.0; }
    void   boundary_stress_term(const Particles &, double &, double &) const {}
  };
} // namespace mhbs::micro::dem
