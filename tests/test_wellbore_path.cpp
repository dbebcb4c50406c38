// Path following of the wellbore (loading/control = closure): the bordered
// Newton system against pressure control and the closed form, the limit-point
// rule on hand-made paths, restart on a closure-controlled path, bad input.
#include "macro/analytic_solutions.h"
#include "macro/wellbore.h"
#include "micro/input_error.h"
#include "tests/wellbore_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

using namespace mhbs::macro;
namespace fs = std::filesystem;

namespace
{
  WellboreParameters cavity(const std::string &model)
  {
    WellboreParameters p  = mhbs::test::cavity_problem(model, 3, 2);
    p.checkpoint_interval = 0;
    return p;
  }

  /// The Mohr–Coulomb cavity under closure control: 6 steps to 1.5 mm, the floor at the unsupported hole.
  WellboreParameters closure_path()
  {
    WellboreParameters p = cavity("mohr_coulomb");
    p.load_control       = "closure";
    p.closure            = 1.5e-3;
    p.mud_pressure       = 10e6;
    p.load_steps         = 6;
    return p;
  }

  std::string fresh_dir(const std::string &name)
  {
    const fs::path d = fs::temp_directory_path() / ("mhbs_path_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d.string();
  }

  LoadStepRecord at(double lambda)
  {
    LoadStepRecord r;
    r.lambda       = lambda;
    r.mud_pressure = 15e6 - 4e6 * lambda;
    r.wall_closure = lambda * 1e-3;
    return r;
  }
} // namespace

TEST(WellborePath, ClosureControlEqualsPressureControlWhereBothConverge)
{
  // A Mohr–Coulomb drawdown that stands: closure control with a closure target
  // beyond the pressure-controlled end stops at loading/mud_pressure and must
  // give the same state. Both solve R = 0 to the Newton tolerance 1e-9 |F|;
  // the closure's sensitivity to that residual is O(1), so 1e-8 relative.
  const auto pressure = run_wellbore(cavity("mohr_coulomb"));
  auto       p        = cavity("mohr_coulomb");
  p.load_control      = "closure";
  p.closure           = 2 * pressure.steps.back().wall_closure;
  p.load_steps        = 15;
  const auto closure  = run_wellbore(p);
  EXPECT_EQ(closure.path_end, "mud_pressure");
  EXPECT_FALSE(closure.limit_point_passed);
  EXPECT_DOUBLE_EQ(closure.steps.back().lambda, 1.0);
  const double u_p = pressure.steps.back().wall_closure, u_c = closure.steps.back().wall_closure;
  EXPECT_NEAR(u_c, u_p, 1e-8 * u_p);
  EXPECT_NEAR(closure.plastic_radius, pressure.plastic_radius, 1e-6 * pressure.plastic_radius);
  ASSERT_TRUE(closure.reference.available);
  EXPECT_LT(closure.reference.error_wall_displacement, 0.01); // the cavity closed form, as pressure control
}

TEST(WellborePath, ElasticClosureStepsMeetTheirTargetsAndKirsch)
{
  // Elastic, isotropic far field: each step prescribes closure u_k = k u*/n, and
  // the mud pressure it finds must be the closed form's, p_w' = p0 − u_k E /
  // ((1 + ν) a). The constraint is linear, so u_k holds to round-off (1e-12);
  // the pressure to the Q2 discretisation error of the wall closure (< 1e-4
  // at this mesh, WellboreElastic.KirschConvergenceQ2).
  auto p         = cavity("elastic");
  p.load_control = "closure";
  p.mud_pressure = 10e6; // the path may go to an unsupported wall
  p.load_steps   = 4;
  p.closure      = 0.5 * 4e6 * (1 + 0.3) * p.inner_radius / 100e6; // half of the closure at p_w' = 1 MPa
  const auto r   = run_wellbore(p);
  EXPECT_EQ(r.path_end, "closure");
  ASSERT_EQ(r.steps.size(), 5u);
  const double p0 = 5e6, a = p.inner_radius, E = 100e6, nu = 0.3;
  for (std::size_t k = 1; k < r.steps.size(); ++k)
    {
      const double u = double(k) / 4 * p.closure;
      EXPECT_NEAR(r.steps[k].wall_closure, u, 1e-12 * p.closure) << "step " << k;
      const double pw_exact = p0 - u * E / ((1 + nu) * a), pw = r.steps[k].mud_pressure - p.pore_pressure;
      EXPECT_NEAR(pw, pw_exact, 1e-4 * (p0 - pw_exact)) << "step " << k;
      EXPECT_EQ(r.steps[k].newton_iterations, 1u) << "linear: one bordered solve per step";
    }
}

TEST(WellborePath, LimitPointIsTheLargestLoadFactorOnlyIfThePathTurns)
{
  // Hand-made paths: rising then falling by 5 %: the peak; monotone: none; a
  // fall of 5e-4 of the peak (below the 1e-3 margin): none; a peak at the end: none.
  std::vector<LoadStepRecord> turns{at(0), at(0.5), at(0.8), at(0.9), at(0.88), at(0.855)};
  ASSERT_TRUE(limit_point_step(turns));
  EXPECT_EQ(*limit_point_step(turns), 3u);
  EXPECT_FALSE(limit_point_step({at(0), at(0.5), at(0.8), at(0.9)}));
  EXPECT_FALSE(limit_point_step({at(0), at(0.5), at(0.9), at(0.90 - 4.5e-4)}));
  EXPECT_FALSE(limit_point_step({at(0), at(0.9), at(0.85), at(0.95)}));
  EXPECT_FALSE(limit_point_step({at(0), at(0.9)}));
}

TEST(WellborePath, RestartOnAClosurePathIsBitwise)
{
  // The closure increment (after cutbacks, the halved one) is in the checkpoint:
  // 3 steps, stop, restart for the rest = the uninterrupted run, bit for bit.
  auto p                = closure_path();
  p.checkpoint_interval = 1;
  p.output_directory    = fresh_dir("full");
  const auto full       = run_wellbore(p);
  p.output_directory    = fresh_dir("first");
  p.stop_after_steps    = 3;
  const auto first      = run_wellbore(p);
  EXPECT_FALSE(first.complete);
  EXPECT_EQ(first.path_end, "stopped");
  p.restart_directory = p.output_directory;
  p.output_directory  = fresh_dir("second");
  p.stop_after_steps  = 0;
  const auto second   = run_wellbore(p);
  ASSERT_EQ(second.steps.size(), full.steps.size());
  for (std::size_t k = 0; k < full.steps.size(); ++k)
    {
      EXPECT_EQ(second.steps[k].lambda, full.steps[k].lambda) << "step " << k;
      EXPECT_EQ(second.steps[k].wall_closure, full.steps[k].wall_closure) << "step " << k;
    }
  EXPECT_EQ(second.path_end, full.path_end);
}

TEST(WellborePath, BadClosureControlInputIsAnInputError)
{
  auto p         = cavity("mohr_coulomb");
  p.load_control = "closure";
  p.closure      = 0; // no target
  EXPECT_THROW(run_wellbore(p), mhbs::InputError);
  p.closure      = 1e-3;
  p.mud_pressure = 16e6; // above the in-situ stress: closure control closes the hole
  EXPECT_THROW(run_wellbore(p), mhbs::InputError);
  p.load_control = "arc_length";
  EXPECT_THROW(run_wellbore(p), mhbs::InputError);
}

TEST(WellborePath, BreakoutStartsWhereKirschHoopStressPeaksAndGrows)
{
  // σH' = 6, σh' = 4 MPa; the wall traction goes from σ0·n to p_w' = 1 MPa, so
  // the wall stresses move linearly from the undisturbed ones to Kirsch's:
  // θ = 90°: σθ = 6 + λ(3σH' − σh' − p_w' − 6) = 6 + 7λ, σr = 4 − 3λ;
  // θ = 0°:  σθ = 4 + λ(3σh' − σH' − p_w' − 4) = 4 + λ,  σr = 6 − 5λ.
  // In-plane Mohr–Coulomb (c = 0.6 MPa, φ = 20°: Kp = 2.0396, σc = 1.7137 MPa)
  // yields where σθ = σc + Kp σr: at θ = 90° for λ ≥ 0.2951, at θ = 0° only for
  // λ ≥ 0.888. So the first failed step lies at λ ≥ 0.2951 and, the Gauss points
  // sitting at r ≈ 1.01a (hoop stress ~2 % lower), within two steps of 0.05; it
  // is a breakout centred on θ = 90°, narrower than the quarter wall, that widens
  // and deepens.
  auto p                        = cavity("mohr_coulomb");
  p.material.constants.strength = StrengthPlanes::in_plane;
  p.outer_boundary              = "in_situ";
  p.sigma_H                     = 16e6;
  p.sigma_h                     = 14e6;
  p.load_steps                  = 20;
  const auto  r                 = run_wellbore(p);
  std::size_t first             = 0;
  for (std::size_t k = 0; k < r.steps.size() && first == 0; ++k)
    if (r.steps[k].breakout_width_deg > 0)
      first = k;
  ASSERT_GT(first, 0u) << "no breakout";
  EXPECT_GE(r.steps[first].lambda, 0.2951 - 1e-3);
  EXPECT_LE(r.steps[first - 1].lambda, 0.2951 + 0.05) << "onset far beyond the wall's Kirsch value";
  EXPECT_LT(r.steps[first].breakout_width_deg, 90.0);
  EXPECT_GT(r.steps[first].breakout_depth, 0.0);
  for (std::size_t k = first + 1; k < r.steps.size(); ++k)
    {
      EXPECT_GE(r.steps[k].breakout_width_deg, r.steps[k - 1].breakout_width_deg) << "step " << k;
      EXPECT_GE(r.steps[k].breakout_depth, r.steps[k - 1].breakout_depth) << "step " << k;
      EXPECT_LE(r.steps[k].breakout_width_deg, 180.0);
    }
  EXPECT_GT(r.steps.back().breakout_width_deg, r.steps[first].breakout_width_deg);
  EXPECT_GT(r.plastic_radius_y, r.plastic_radius) << "deeper along sigma_h";
}

TEST(WellborePath, AndersonMixingKeepsTheConstraintAndTheAnswer)
{
  // solver/anderson_depth = 2 on a closure-controlled Mohr–Coulomb path: the mix
  // is an affine combination of corrected iterates, each on the closure
  // constraint, so every step still ends at its closure (1e-12 relative), and
  // the equilibrium is the plain Newton one to the Newton bound (1e-6 of the
  // load factor: both stop at |R| ≤ 1e-9 |F|).
  auto       p     = closure_path();
  const auto plain = run_wellbore(p);
  p.anderson_depth = 2;
  const auto mixed = run_wellbore(p);
  ASSERT_EQ(mixed.steps.size(), plain.steps.size());
  for (std::size_t k = 1; k < mixed.steps.size(); ++k)
    {
      EXPECT_NEAR(mixed.steps[k].wall_closure, plain.steps[k].wall_closure, 1e-12 * p.closure) << "step " << k;
      EXPECT_NEAR(mixed.steps[k].lambda, plain.steps[k].lambda, 1e-6 * plain.steps[k].lambda) << "step " << k;
    }
}
