// The deal.II wellbore against closed forms: Kirsch (elastic, anisotropic far
// field) with measured convergence orders, and the Mohr–Coulomb cavity (Salençon)
// for associated and non-associated flow.
#include "macro/analytic_solutions.h"
#include "macro/wellbore.h"
#include "macro/wellbore/problem.h"
#include "micro/input_error.h"
#include "micro/numerical_failure.h"
#include "tests/wellbore_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

using namespace mhbs::macro;

namespace
{
  WellboreParameters base(const std::string &model, unsigned refinements, unsigned degree)
  {
    return mhbs::test::cavity_problem(model, refinements, degree);
  }

  double order(double e_coarse, double e_fine) { return std::log2(e_coarse / e_fine); }

  struct L2Errors
  {
    double u, sigma;
  };

  /// Kirsch with the anisotropic far field 20/15 MPa at one refinement level.
  L2Errors kirsch_errors(unsigned refinements, unsigned degree)
  {
    auto p       = base("elastic", refinements, degree);
    p.sigma_H    = 20e6;
    p.load_steps = 1;
    const auto r = run_wellbore(p);
    EXPECT_TRUE(r.reference.available);
    std::cout << "Q" << degree << " refinement " << refinements << ": dofs " << r.n_dofs << "  |e_u| "
              << r.reference.error_displacement_l2 << "  |e_sigma| " << r.reference.error_stress_l2 << "  wall "
              << r.reference.error_wall_displacement << "\n";
    return {r.reference.error_displacement_l2, r.reference.error_stress_l2};
  }
} // namespace

TEST(WellboreElastic, KirschConvergenceQ2)
{
  // Q2 on a curved (exact-geometry) mesh: expected orders 3 (displacement L2) and
  // 2 (stress L2); 0.2 below allows for pre-asymptotic meshes.
  const L2Errors coarse = kirsch_errors(3, 2), fine = kirsch_errors(4, 2);
  EXPECT_GT(order(coarse.u, fine.u), 2.8);
  EXPECT_GT(order(coarse.sigma, fine.sigma), 1.8);
  EXPECT_LT(fine.u, 1e-5);
}

TEST(WellboreElastic, KirschConvergenceQ1)
{
  const L2Errors coarse = kirsch_errors(3, 1), fine = kirsch_errors(4, 1);
  EXPECT_GT(order(coarse.u, fine.u), 1.8);         // expected 2
  EXPECT_GT(order(coarse.sigma, fine.sigma), 0.9); // expected 1
}

TEST(WellboreElastic, LinearProblemNeedsOneNewtonStepPerLoadStep)
{
  auto p       = base("elastic", 3, 2);
  p.load_steps = 4;
  const auto r = run_wellbore(p);
  ASSERT_EQ(r.steps.size(), 5u);
  for (std::size_t i = 1; i < r.steps.size(); ++i)
    EXPECT_EQ(r.steps[i].newton_iterations, 1u);
  // Closure grows linearly with the drawdown: Lamé, u = Δp a / (2G).
  const double G = 100e6 / 2.6;
  EXPECT_NEAR(r.steps.back().wall_closure, 4e6 * 0.1 / (2 * G), 1e-6 * 4e6 * 0.1 / (2 * G));
  EXPECT_NEAR(r.steps[2].wall_closure, 0.5 * r.steps.back().wall_closure, 1e-9);
}

namespace
{
  void check_cavity(double psi)
  {
    // Default refinement (4) and degree (2): the issue asks for ≤ 0.5 % error.
    auto p                       = base("mohr_coulomb", 4, 2);
    p.material.constants.psi_deg = psi;
    p.load_steps                 = 20;
    const auto r                 = run_wellbore(p);
    ASSERT_TRUE(r.reference.available);
    EXPECT_EQ(r.reference.name, "mohr_coulomb_cavity");
    std::cout << "psi " << psi << ": Rp " << r.plastic_radius << " (exact " << r.reference.plastic_radius_exact
              << ")  closure " << r.steps.back().wall_closure << " (exact " << r.reference.wall_closure_exact
              << ")  e_Rp " << r.reference.error_plastic_radius << "  e_u " << r.reference.error_wall_displacement
              << "  e_sigma " << r.reference.error_stress_l2 << "  Newton " << r.total_newton_iterations << "\n";
    EXPECT_GT(r.reference.plastic_radius_exact, 1.3 * p.inner_radius) << "a real plastic zone";
    EXPECT_LT(r.reference.error_plastic_radius, 5e-3);
    EXPECT_LT(r.reference.error_wall_displacement, 5e-3);
    EXPECT_LT(r.reference.error_stress_l2, 5e-3);
    EXPECT_NEAR(r.plastic_radius_y, r.plastic_radius, 5e-3 * r.plastic_radius) << "isotropy";
  }
} // namespace

TEST(WellboreMohrCoulomb, CavityNonAssociated) { check_cavity(0.0); }
TEST(WellboreMohrCoulomb, CavityAssociated) { check_cavity(20.0); }

TEST(WellboreMohrCoulomb, CavityConvergesUnderRefinement)
{
  double e[3];
  for (unsigned k = 0; k < 3; ++k)
    {
      auto p       = base("mohr_coulomb", 2 + k, 2);
      p.load_steps = 10;
      e[k]         = run_wellbore(p).reference.error_wall_displacement;
      std::cout << "MC refinement " << 2 + k << ": e_u(wall) " << e[k] << "\n";
    }
  EXPECT_LT(e[2], e[0]);
  EXPECT_GT(order(e[0], e[2]) / 2, 1.0) << "at least first order in h";
}

TEST(WellboreMohrCoulomb, NewtonConvergesQuadratically)
{
  // With the consistent tangent, once the relative residual r is below 0.1 (and
  // after the first iteration, whose tangent is the committed elastic one) each
  // iteration satisfies r_{k+1} ≤ K r_k² + 1e-12 (round-off floor), K = 10. A
  // merely convergent tangent (r_{k+1} ≈ ρ r_k, ρ ~ 0.1) fails it as soon as
  // r_k < 0.01, where ρ r_k > K r_k².
  auto       p       = base("mohr_coulomb", 3, 2);
  const auto r       = run_wellbore(p);
  unsigned   checked = 0;
  for (const auto &s : r.steps)
    if (s.yielding_points > 0)
      for (std::size_t k = 1; k + 1 < s.residuals.size(); ++k)
        if (s.residuals[k] < 0.1)
          {
            EXPECT_LT(s.residuals[k + 1], 10 * s.residuals[k] * s.residuals[k] + 1e-12)
                << "step lambda " << s.lambda << ", iteration " << k;
            ++checked;
          }
  EXPECT_GE(checked, 5u);
}

TEST(WellboreMohrCoulomb, SofteningLiesBetweenPeakAndResidualCohesion)
{
  // Cohesion softening from c to c_res: the closure must lie between the perfectly
  // plastic solutions with c and with c_res (monotone in c), strictly inside.
  auto peak = base("mohr_coulomb", 3, 2), residual = peak, soft = peak;
  residual.material.constants.c             = 0.3e6;
  soft.material.constants.softening_modulus = -2e6;
  soft.material.constants.c_residual        = 0.3e6;
  soft.material.softening_length            = 0.01;
  soft.outer_boundary = peak.outer_boundary = residual.outer_boundary = "in_situ";
  const double u_peak                                                 = run_wellbore(peak).steps.back().wall_closure;
  const double u_res  = run_wellbore(residual).steps.back().wall_closure;
  const double u_soft = run_wellbore(soft).steps.back().wall_closure;
  EXPECT_GT(u_soft, u_peak * (1 + 1e-3));
  EXPECT_LT(u_soft, u_res * (1 - 1e-3));
}

TEST(WellboreMohrCoulomb, BitwiseForAnyMaterialThreadCount)
{
  // The material pass updates the Gauss points in parallel; results must not
  // depend on the number of threads (nor on a previous run in the process).
  auto       p = base("mohr_coulomb", 3, 2);
  const auto a = run_wellbore(p);
  p.threads    = 2;
  const auto b = run_wellbore(p);
  EXPECT_EQ(a.steps.back().wall_closure, b.steps.back().wall_closure);
  EXPECT_EQ(a.plastic_radius, b.plastic_radius);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i)
    EXPECT_EQ(a.steps[i].residuals, b.steps[i].residuals) << "step " << i;
}

TEST(WellboreInput, BadParametersAreInputErrors)
{
  auto p         = base("elastic", 1, 1);
  p.inner_radius = -1;
  EXPECT_THROW(run_wellbore(p), mhbs::InputError);
  p         = base("mohr_coulomb", 1, 1);
  p.sigma_H = 5e6; // below the pore pressure
  EXPECT_THROW(run_wellbore(p), mhbs::InputError);
}

// No equilibrium after the cutbacks is a numerical failure, not a bad input.
TEST(WellboreInput, NoEquilibriumIsANumericalFailure)
{
  auto p                  = base("mohr_coulomb", 2, 2);
  p.mud_pressure          = 0;
  p.load_steps            = 1;
  p.max_cutbacks          = 0;
  p.max_newton_iterations = 3;
  try
    {
      run_wellbore(p);
      FAIL() << "the drawdown found an equilibrium";
    }
  catch (const mhbs::NumericalFailure &e)
    {
      EXPECT_EQ(std::string(e.what()).rfind("wellbore: no equilibrium at mud pressure", 0), 0u) << e.what();
    }
}

// How a pass over the points ends: a bug with its own type at once (an internal
// error), a bad input or a model that cannot start as one InputError on every rank.
TEST(WellboreInput, APassEndsOnABugWithItsType)
{
  using mhbs::macro::wellbore::end_collectively;
  EXPECT_NO_THROW(end_collectively(MPI_COMM_WORLD, nullptr));
  EXPECT_THROW(end_collectively(MPI_COMM_WORLD, std::make_exception_ptr(std::logic_error("a bug"))), std::logic_error);
  EXPECT_THROW(end_collectively(MPI_COMM_WORLD, std::make_exception_ptr(std::out_of_range("a bug"))),
               std::out_of_range);
  try
    {
      end_collectively(MPI_COMM_WORLD, std::make_exception_ptr(mhbs::NumericalFailure("rve preparation: no reach")));
      FAIL() << "nothing was thrown";
    }
  catch (const mhbs::InputError &e)
    {
      EXPECT_STREQ(e.what(), "rve preparation: no reach");
    }
}

TEST(WellboreMohrCoulomb, InPlaneStrengthIsTheCavityClosedFormWhateverSigmaZ)
{
  // ν = 0.1 makes σz' = ν (σr' + σθ') the minor principal stress at the wall:
  // there the closed form's stress lies outside the three-dimensional criterion
  // (checked first, so the test means something), but on the in-plane one, which
  // is the closed form's own whatever σz; the FE solution must then meet the
  // cavity's 0.5 % as the 3D model does with ν = 0.3.
  auto p                        = base("mohr_coulomb", 4, 2);
  p.material.constants.nu       = 0.1;
  p.load_steps                  = 20;
  p.material.constants.strength = StrengthPlanes::in_plane;
  const auto  &k                = p.material.constants;
  const double p0 = p.sigma_H - p.pore_pressure, p_i = p.mud_pressure - p.pore_pressure;
  const auto wall = MohrCoulombCavity(p.inner_radius, p0, p_i, k.E, k.nu, k.c, k.phi_deg, k.psi_deg).at(p.inner_radius);
  Mandel6    s0   = Mandel6::Zero(); // tension positive, r along x
  s0[0] = -wall.sigma_r, s0[1] = -wall.sigma_theta, s0[2] = -wall.sigma_z;
  MohrCoulombMaterial three_d = k;
  three_d.strength            = StrengthPlanes::three_dimensional;
  EXPECT_GT(mohr_coulomb_yield(three_d, s0, 0), 0.1 * k.c) << "sigma_z minor: outside the 3D surface";
  EXPECT_NEAR(mohr_coulomb_yield(k, s0, 0), 0.0, 1e-9 * p0) << "on the in-plane surface";
  const auto r = run_wellbore(p);
  ASSERT_TRUE(r.reference.available);
  EXPECT_LT(r.reference.error_plastic_radius, 5e-3);
  EXPECT_LT(r.reference.error_wall_displacement, 5e-3);
  EXPECT_LT(r.reference.error_stress_l2, 5e-3);
}
