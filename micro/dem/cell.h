// The boundary kind as a compile-time policy of the engine's contact kernels.
//
// The force and neighbour kernels ask the cell for the branch vector between two
// particle centres (minimum image) and never look at coordinates otherwise, so a
// periodic deforming cell (SPEC §6: a 2×2 cell following an imposed velocity
// gradient, Lees–Edwards-style images) is one more policy with the same two
// members, used through the same templated kernels — no virtual call per contact.
#pragma once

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
  };
} // namespace mhbs::micro::dem
