// Servo consolidation to a target effective stress (compression positive), one
// loop for both boundaries: the biaxial test's walls (consolidate, servo_walls)
// and the periodic RVE's cell (consolidate_cell). A control step sets the
// boundary velocities from the current stress, the system steps, and every 200
// steps the stress and the unbalanced-force ratio are checked.
#pragma once

#include "micro/dem/system.h"

#include <Eigen/Dense>

#include <cstdint>
#include <functional>

namespace mhbs::micro
{
  /// The shared loop: `control()` before each step; every `check_every` steps
  /// `converged()` may end it, otherwise progress(steps / max_steps) is called.
  /// Returns the steps taken.
  template <class Sys, class Control, class Converged>
  std::uint64_t run_until_equilibrium(Sys &sys, Control &&control, Converged &&converged, std::uint64_t max_steps,
                                      const std::function<void(double)> &progress = {}, std::uint64_t check_every = 200)
  {
    std::uint64_t n = 0;
    for (; n < max_steps; ++n)
      {
        control();
        sys.step();
        if (n % check_every == check_every - 1)
          {
            if (converged())
              {
                ++n;
                break;
              }
            if (progress)
              progress(double(n) / max_steps);
          }
      }
    return n;
  }

  /// Servo-controls the walls towards (σxx, σyy) until both are within
  /// `tol` and the unbalanced-force ratio is below `ufr_tol`, or `max_steps`.
  /// Leaves the walls at rest. Returns the steps taken.
  std::uint64_t consolidate(dem::DemSystem &sys, double sxx, double syy, double gain, double tol, double ufr_tol,
                            std::uint64_t max_steps, const std::function<void(double)> &progress = {});

  /// Sets the lateral (or all four) wall velocities of one servo step.
  void servo_walls(dem::DemSystem &sys, bool lateral, double sigma_target, double gain);

  /// Affine stiffness of the cell, (1/A) Σ k d² n_x⁴, (1/A) Σ k d² n_y⁴ and the
  /// shear one (2/A) Σ k d² n_x² n_y² over the touching pairs and intact bonds:
  /// upper bounds of dσxx/dεxx, dσyy/dεyy and dσxy/dγ that scale the cell servo.
  struct CellStiffness
  {
    double xx = 0, yy = 0, xy = 0;
  };
  CellStiffness affine_cell_stiffness(const dem::PeriodicSystem &sys);

  /// One servo component of the cell's velocity gradient (tension positive):
  /// removes `gain` of the stress error σ − target (compression positive) per
  /// step of the affine stiffness E, capped at ±max_rate; a cell without
  /// contacts (E = 0) shortens at max_rate while σ is below the target.
  double servo_rate(double sigma, double target, double E, double gain, double dt, double max_rate);

  /// Servo-controls the diagonal of the cell's velocity gradient towards an
  /// isotropic σ (each axis: gain × error / affine stiffness per step, capped at
  /// max_rate) until |σii/σ − 1| < tol and the unbalanced-force ratio < ufr_tol,
  /// or max_steps. The shear rate stays zero (σxy is neither controlled nor
  /// checked). Leaves L = 0. Returns the steps taken.
  std::uint64_t consolidate_cell(dem::PeriodicSystem &sys, double sigma, double gain, double max_rate, double tol,
                                 double ufr_tol, std::uint64_t max_steps,
                                 const std::function<void(double)> &progress = {});

  /// The same towards a full 2×2 effective stress (symmetric part used; σxx,
  /// σyy > 0): L00, L11 servo σxx, σyy and L01 = L10 servo σxy with the affine
  /// shear stiffness (2/A) Σ k lx² ly²/d². Converged when |σii/σ'ii − 1| < tol
  /// and |σxy − σ'xy| < tol (σ'xx + σ'yy)/2, with the unbalanced-force ratio.
  /// Throws std::invalid_argument for a non-positive σ'xx or σ'yy.
  std::uint64_t consolidate_cell(dem::PeriodicSystem &sys, const Eigen::Matrix2d &sigma, double gain, double max_rate,
                                 double tol, double ufr_tol, std::uint64_t max_steps,
                                 const std::function<void(double)> &progress = {});
} // namespace mhbs::micro
