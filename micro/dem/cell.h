// The boundary kind as a compile-time policy of the engine's contact kernels.
//
// The force and neighbour kernels ask the cell for the branch vector between two
// particle centres (minimum image) and for the relative velocity correction of
// that image, and never look at coordinates otherwise, so the walled box and the
// periodic deforming cell (SPEC §6) share the same templated kernels — no virtual
// call per contact.
#pragma once

#include <cmath>

namespace mhbs::micro::dem
{
  /// A box bounded by walls: the branch vector is the plain difference.
  struct WalledCell
  {
    static constexpr bool periodic = false;
    /// Turns the raw difference (xj − xi, yj − yi) into the branch vector.
    void branch(double &, double &) const {}
    /// Relative velocity correction of an image (zero without images).
    void image_velocity(double, double, double &, double &) const {}
    /// Mean spin added to every particle's stored angular velocity (none).
    double spin() const { return 0.0; }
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
    static constexpr bool periodic = true;
    double H[2][2]    = {{1, 0}, {0, 1}}; ///< cell matrix, H[row][col] [m]
    double Hinv[2][2] = {{1, 0}, {0, 1}};
    double L[2][2]    = {{0, 0}, {0, 0}}; ///< imposed velocity gradient [1/s], tension positive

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
    double width_across(int c) const
    {
      return area() / std::hypot(H[0][c], H[1][c]);
    }
    double spin() const { return 0.5 * (L[1][0] - L[0][1]); }

    void fractional(double x, double y, double &s0, double &s1) const
    {
      s0 = Hinv[0][0] * x + Hinv[0][1] * y;
      s1 = Hinv[1][0] * x + Hinv[1][1] * y;
    }
    /// Minimum image of a raw difference.
    void branch(double &dx, double &dy) const { reduce(dx, dy, [](double s) { return std::nearbyint(s); }); }
    /// Adds L·l to the relative fluctuating velocity (see above).
    void image_velocity(double lx, double ly, double &dvx, double &dvy) const
    {
      dvx += L[0][0] * lx + L[0][1] * ly;
      dvy += L[1][0] * lx + L[1][1] * ly;
    }
    /// Maps a position into the cell (fractional coordinates in [0, 1)).
    void wrap(double &x, double &y) const { reduce(x, y, [](double s) { return std::floor(s); }); }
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
  };
} // namespace mhbs::micro::dem
