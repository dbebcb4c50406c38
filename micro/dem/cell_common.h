// What both boundary policies of the engine (walled_cell.h, periodic_cell.h)
// share: the stress type and the fused kick-and-drift loop of their drift().
//
// The boundary kind is a compile-time policy of the engine.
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
//   boundary_forces(...)         wall–disk forces (periodic: none); by particle
//                                ranges: boundary_forces_range(), sum_boundary_forces()
//   boundary_stiffness()         the stiffness a disk may see from the boundary (time step)
//   area()                       the area of the stress average
//   boundary_stress_term(...)    the walls' Love–Weber term (periodic: none)
//   midpoint(...)                the centre of a bond (through the image if periodic)
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace mhbs::micro::dem
{
  /// Symmetric 2D stress, compression positive [Pa].
  struct Stress
  {
    double xx = 0, yy = 0, xy = 0;
  };

  /// What a cell's drift() moves: the particle arrays and the neighbour
  /// reference positions.
  struct DriftArrays
  {
    double       *x, *y, *th;
    const double *vx, *vy, *om, *xr, *yr;
    std::size_t   n;
  };

  namespace detail
  {
    /// One thread's loop (no thread team): the particles are independent, so
    /// the loop is vectorised. Kick and move are
    /// taken by value: through references the compiler assumed a store could
    /// move their array pointers and ran the loop scalar.
    /// Particles [lo, hi); the parallel step calls it for each thread's range.
    template <class Kick, class Move>
    double serial_kick_and_drift(std::int64_t lo, std::int64_t hi, const Kick kick, const Move move)
    {
      double moved2 = 0;
      // clang-format off (version 14 mangles the reduction clause)
#pragma omp simd reduction(max : moved2)
      // clang-format on
      for (std::int64_t k = lo; k < hi; ++k)
        {
          kick(k);
          moved2 = std::max(moved2, move(k));
        }
      return moved2;
    }

    /// The fused first half kick and drift of the cells' drift() on one thread
    /// (the parallel step runs serial_kick_and_drift() on each thread's range):
    /// kick(k), then move(k) advances particle k and returns its squared
    /// displacement against the neighbour reference; returns the largest.
    template <class Kick, class Move>
    double kick_and_drift(const DriftArrays &a, const Kick &kick, const Move &move)
    {
      return serial_kick_and_drift(0, static_cast<std::int64_t>(a.n), kick, move);
    }
  } // namespace detail
} // namespace mhbs::micro::dem
