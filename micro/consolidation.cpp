#include "micro/consolidation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mhbs::micro
{
  using dem::DemSystem;
  using dem::PeriodicSystem;
  using dem::Stress;

  namespace
  {
    /// Servo velocity of a wall pair: the walls move apart by 2·v·dt per step,
    /// changing the stress by ≈ k_w v dt / L, with k_w the stiffness of the
    /// contacts of one wall; `gain` is the fraction of the error removed per step.
    double servo_velocity(const DemSystem &sys, int w0, int w1, double sigma, double target, double length, double gain)
    {
      const dem::Walls &walls    = sys.cell.walls;
      const double      contacts = std::max(1.0, 0.5 * (walls.contacts[w0] + walls.contacts[w1]));
      const double      k_w      = walls.kn * contacts;
      return gain * (sigma - target) * length / (k_w * sys.dt);
    }

    void set_L(PeriodicSystem &sys, double l00, double l01, double l10, double l11)
    {
      sys.cell.L[0][0] = l00, sys.cell.L[0][1] = l01, sys.cell.L[1][0] = l10, sys.cell.L[1][1] = l11;
    }

    /// The cell servo; `control_shear` false keeps L01 = L10 = 0 and does not check σxy.
    std::uint64_t servo_cell(PeriodicSystem &sys, const Stress &target, bool control_shear, double gain,
                             double max_rate, double tol, double ufr_tol, std::uint64_t max_steps,
                             const std::function<void(double)> &progress = {})
    {
      auto control = [&] {
        const Stress        s = sys.love_weber_stress();
        const CellStiffness E = affine_cell_stiffness(sys);
        // Shear: L01 = L10 = r lowers the compression-positive σxy by Exy r dt.
        const double rxy =
            control_shear
                ? (E.xy > 0 ? std::clamp(gain * (s.xy - target.xy) / (E.xy * sys.dt), -max_rate, max_rate) : 0.0)
                : 0.0;
        set_L(sys, servo_rate(s.xx, target.xx, E.xx, gain, sys.dt, max_rate), rxy, rxy,
              servo_rate(s.yy, target.yy, E.yy, gain, sys.dt, max_rate));
      };
      auto converged = [&] {
        const Stress w = sys.love_weber_stress();
        return std::abs(w.xx / target.xx - 1) < tol && std::abs(w.yy / target.yy - 1) < tol &&
               (!control_shear || std::abs(w.xy - target.xy) < tol * 0.5 * (target.xx + target.yy)) &&
               sys.unbalanced_force_ratio() < ufr_tol;
      };
      const std::uint64_t n = run_until_equilibrium(sys, control, converged, max_steps, progress);
      set_L(sys, 0, 0, 0, 0);
      return n;
    }
  } // namespace

  CellStiffness affine_cell_stiffness(const PeriodicSystem &sys)
  {
    const auto &p   = sys.particles;
    double      exx = 0, eyy = 0, exy = 0;
    auto        add = [&](std::uint32_t a, std::uint32_t b, double k) {
      double lx = p.x[b] - p.x[a], ly = p.y[b] - p.y[a];
      sys.cell.branch(lx, ly);
      const double d2 = lx * lx + ly * ly;
      exx += k * lx * lx * lx * lx / d2, eyy += k * ly * ly * ly * ly / d2;
      exy += 2 * k * lx * lx * ly * ly / d2;
    };
    for (std::size_t k = 0; k < sys.pairs.size(); ++k)
      if (sys.pairs.fn[k] > 0)
        add(sys.pairs.i[k], sys.pairs.j[k], sys.contact.kn);
    for (std::size_t k = 0; k < sys.bonds.size(); ++k)
      if (sys.bonds.state[k].intact)
        add(sys.bonds.i[k], sys.bonds.j[k], sys.bonds.params[k].kn);
    const double A = sys.cell.area();
    return {exx / A, eyy / A, exy / A};
  }

  double servo_rate(double sigma, double target, double E, double gain, double dt, double max_rate)
  {
    // Compression positive: σ below target → shorten (negative L).
    const double r = E > 0 ? gain * (sigma - target) / (E * dt) : (sigma < target ? -max_rate : 0.0);
    return std::clamp(r, -max_rate, max_rate);
  }

  void servo_walls(DemSystem &sys, bool lateral_only, double target, double gain)
  {
    using namespace dem;
    Walls       &walls   = sys.cell.walls;
    const Stress s       = walls.stress();
    const double vx      = servo_velocity(sys, wall_left, wall_right, s.xx, target, walls.height(), gain);
    walls.vel[wall_left] = -vx, walls.vel[wall_right] = vx;
    if (!lateral_only)
      {
        const double vy        = servo_velocity(sys, wall_bottom, wall_top, s.yy, target, walls.width(), gain);
        walls.vel[wall_bottom] = -vy, walls.vel[wall_top] = vy;
      }
  }

  std::uint64_t consolidate(DemSystem &sys, double sxx, double syy, double gain, double tol, double ufr_tol,
                            std::uint64_t max_steps, const std::function<void(double)> &progress)
  {
    using namespace dem;
    Walls &walls   = sys.cell.walls;
    auto   control = [&] {
      const Stress s  = walls.stress();
      const double vx = servo_velocity(sys, wall_left, wall_right, s.xx, sxx, walls.height(), gain);
      const double vy = servo_velocity(sys, wall_bottom, wall_top, s.yy, syy, walls.width(), gain);
      walls.vel       = {-vx, vx, -vy, vy};
    };
    auto converged = [&] {
      const Stress w = walls.stress();
      return std::abs(w.xx / sxx - 1) < tol && std::abs(w.yy / syy - 1) < tol && sys.unbalanced_force_ratio() < ufr_tol;
    };
    const std::uint64_t n = run_until_equilibrium(sys, control, converged, max_steps, progress);
    walls.vel             = {0, 0, 0, 0};
    return n;
  }

  std::uint64_t consolidate_cell(PeriodicSystem &sys, double sigma, double gain, double max_rate, double tol,
                                 double ufr_tol, std::uint64_t max_steps, const std::function<void(double)> &progress)
  {
    return servo_cell(sys, {sigma, sigma, 0.0}, false, gain, max_rate, tol, ufr_tol, max_steps, progress);
  }

  std::uint64_t consolidate_cell(PeriodicSystem &sys, const Eigen::Matrix2d &sigma, double gain, double max_rate,
                                 double tol, double ufr_tol, std::uint64_t max_steps,
                                 const std::function<void(double)> &progress)
  {
    const Stress t{sigma(0, 0), sigma(1, 1), 0.5 * (sigma(0, 1) + sigma(1, 0))};
    if (!(t.xx > 0) || !(t.yy > 0))
      throw std::invalid_argument("consolidate_cell: the target's normal stresses must be positive");
    return servo_cell(sys, t, true, gain, max_rate, tol, ufr_tol, max_steps, progress);
  }
} // namespace mhbs::micro
