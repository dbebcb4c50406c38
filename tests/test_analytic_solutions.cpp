// The closed-form references are themselves checked against the equations they
// solve (equilibrium, yield condition, flow rule, continuity), independently of FE.
#include "macro/analytic_solutions.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs::macro;

namespace
{
  // Wellbore-like case: a = 0.1 m, p0' = 5 MPa, p_i' = 1 MPa, E = 100 MPa.
  MohrCoulombCavity cavity(double psi) { return {0.1, 5e6, 1e6, 100e6, 0.3, 0.6e6, 20.0, psi}; }
} // namespace

TEST(AnalyticSolutions, KirschTractionsAndFarField)
{
  const auto w = kirsch_solution(0.1, 0.3, 0.1, 20e6, 15e6, 2e6, 100e6, 0.3);
  EXPECT_NEAR(w.sigma_r, 2e6, 1e-6);     // wall pressure
  EXPECT_NEAR(w.tau_r_theta, 0.0, 1e-6); // free of shear
  const auto f = kirsch_solution(1e4, 0.0, 0.1, 20e6, 15e6, 2e6, 100e6, 0.3);
  EXPECT_NEAR(f.sigma_r, 20e6, 1e-3 * 20e6); // far field along x is σH
  EXPECT_NEAR(kirsch_solution(0.1, 0.0, 0.1, 20e6, 15e6, 0, 1, 0.3).sigma_theta, 3 * 15e6 - 20e6, 1e-6);
}

TEST(AnalyticSolutions, CavityPlasticRadiusAndYieldCondition)
{
  const auto   cav = cavity(0.0);
  const double phi = 20.0 * M_PI / 180, Kp = (1 + std::sin(phi)) / (1 - std::sin(phi));
  EXPECT_GT(cav.plastic_radius(), 0.1);
  // At r = Rp both sides agree and the stresses satisfy σθ = Kp σr + 2c√Kp.
  const double Rp = cav.plastic_radius();
  const auto   in = cav.at(Rp * (1 - 1e-12)), out = cav.at(Rp * (1 + 1e-12));
  EXPECT_NEAR(in.sigma_r, out.sigma_r, 1.0);
  EXPECT_NEAR(in.sigma_theta, out.sigma_theta, 1.0);
  EXPECT_NEAR(in.u_r, out.u_r, 1e-12);
  for (double r : {0.1, 0.12, 0.9 * Rp})
    {
      const auto s = cav.at(r);
      EXPECT_NEAR(s.sigma_theta, Kp * s.sigma_r + 2 * 0.6e6 * std::sqrt(Kp), 1e-3);
    }
  EXPECT_NEAR(cav.at(0.1).sigma_r, 1e6, 1e-6);
}

TEST(AnalyticSolutions, CavityEquilibriumAndFlowRule)
{
  // dσr/dr = (σθ − σr)/r everywhere, and in the plastic zone the plastic strains
  // from total − elastic satisfy ε_r^p + Kψ ε_θ^p = 0 (central differences, h = 1e-6 r).
  for (double psi : {0.0, 10.0, 20.0})
    {
      const auto   cav  = cavity(psi);
      const double Kpsi = (1 + std::sin(psi * M_PI / 180)) / (1 - std::sin(psi * M_PI / 180));
      const double G = 100e6 / 2.6, nu = 0.3;
      for (double r : {0.105, 0.13, 1.1 * cav.plastic_radius(), 0.5})
        {
          const double h = 1e-6 * r;
          const auto   s = cav.at(r), sp = cav.at(r + h), sm = cav.at(r - h);
          const double dsr = (sp.sigma_r - sm.sigma_r) / (2 * h);
          EXPECT_NEAR(dsr, (s.sigma_theta - s.sigma_r) / r, 1e-6 * std::abs(dsr));
          if (r < cav.plastic_radius())
            {
              const double er = (sp.u_r - sm.u_r) / (2 * h), et = s.u_r / r;
              const double dr = -(s.sigma_r - 5e6), dt = -(s.sigma_theta - 5e6); // tension +
              const double eer = ((1 - nu) * dr - nu * dt) / (2 * G), eet = ((1 - nu) * dt - nu * dr) / (2 * G);
              EXPECT_NEAR((er - eer) + Kpsi * (et - eet), 0.0, 1e-7 * std::abs(et)) << "psi " << psi << " r " << r;
              EXPECT_LT(et - eet, 0.0) << "plastic hoop strain shortens the hoop (tension +)";
            }
        }
    }
}

TEST(AnalyticSolutions, CavityDilatancyIncreasesClosure)
{
  EXPECT_GT(-cavity(20.0).wall_displacement(), -cavity(0.0).wall_displacement());
  // Without a plastic zone the cavity is Lamé's: u = −(p0 − p_i) a / (2G).
  const MohrCoulombCavity el(0.1, 5e6, 4e6, 100e6, 0.3, 0.6e6, 20.0, 0.0);
  EXPECT_DOUBLE_EQ(el.plastic_radius(), 0.1);
  EXPECT_NEAR(el.wall_displacement(), -1e6 * 0.1 / (2 * 100e6 / 2.6), 1e-15);
}
