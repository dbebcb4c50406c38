// The periodic deforming cell (the RVE's boundary, SPEC §6) as the engine's
// boundary policy (see cell_common.h for the hooks).
#pragma once

#include "micro/dem/cell_common.h"
#include "micro/dem/particles.h"
#include "micro/numerical_failure.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace mhbs::micro::dem
{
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
      shift(x, y, round_fn(s0), round_fn(s1));
    }
    /// The minimum image's lattice vector of a raw difference, as integers.
    static constexpr bool cached_images = true;
    void                  image(double dx, double dy, std::int8_t &k0, std::int8_t &k1) const
    {
      double s0, s1;
      fractional(dx, dy, s0, s1);
      k0 = static_cast<std::int8_t>(round_nearest(s0)), k1 = static_cast<std::int8_t>(round_nearest(s1));
    }
    /// Subtracts the lattice vector H k (what branch() does once k is known).
    void shift(double &x, double &y, double k0, double k1) const
    {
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
    /// A numerical failure: a too-large shear increment narrows the cell (a smaller step may pass).
    void check_reach(double h) const
    {
      if (!(2 * h < std::min(width_across(1), width_across(0))))
        throw NumericalFailure("periodic cell narrower than twice the interaction reach");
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
      return detail::kick_and_drift(a, kick, begin_drift(a, dt));
    }
    /// The cell's part of a drift (H advances; the map M = H H_ref⁻¹ of the new
    /// cell) and the per-particle move, returning its squared displacement
    /// against M: what drift() and the one-region parallel step share.
    auto begin_drift(const DriftArrays &a, double dt)
    {
      const double L00 = L[0][0], L01 = L[0][1], L10 = L[1][0], L11 = L[1][1];
      const double sp = spin();
      advance(dt);
      double M[2][2];
      affine_map(M);
      return [x = a.x, y = a.y, th = a.th, vx = a.vx, vy = a.vy, om = a.om, xr = a.xr, yr = a.yr, dt, L00, L01, L10,
              L11, sp, M00 = M[0][0], M01 = M[0][1], M10 = M[1][0], M11 = M[1][1]](std::int64_t k) {
        const double x0 = x[k], y0 = y[k];
        x[k] += dt * (vx[k] + L00 * x0 + L01 * y0);
        y[k] += dt * (vy[k] + L10 * x0 + L11 * y0);
        th[k] += dt * (om[k] + sp);
        const double dx = x[k] - (M00 * xr[k] + M01 * yr[k]);
        const double dy = y[k] - (M10 * xr[k] + M11 * yr[k]);
        return dx * dx + dy * dy;
      };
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
    void   boundary_forces_range(const Particles &, double *, double *, std::uint32_t, std::uint32_t) {}
    void   sum_boundary_forces() {}
    double boundary_stiffness() const { return 0.0; }
    void   boundary_stress_term(const Particles &, double &, double &) const {}
  };
} // namespace mhbs::micro::dem
