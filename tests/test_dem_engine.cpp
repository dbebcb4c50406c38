// The DEM engine against independent references: closed-form two-disk impact,
// the bond law's strength limits (Eqs 3–4 evaluated here by hand, not through
// micro::breakage_test), the σw switch, and the Love–Weber identity.
#include "micro/bond_geometry.h"
#include "micro/bond_law.h"
#include "micro/dem/system.h"
#include "micro/hydrate_properties.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs::micro;
using namespace mhbs::micro::dem;

namespace
{
  constexpr double R = 3.8e-3, rho = 2650.0;

  /// Two disks on the x axis, walls far away, no damping.
  DemSystem two_disks(double gap)
  {
    DemSystem s;
    s.damping        = 0.0;
    s.cell.walls.pos = {-1.0, 1.0, -1.0, 1.0};
    s.particles.add(-R - 0.5 * gap, 0.0, R, rho);
    s.particles.add(R + 0.5 * gap, 0.0, R, rho);
    return s;
  }

  /// Makes both disks kinematic: they move only with the velocities we set.
  void make_kinematic(DemSystem &s)
  {
    for (std::size_t k = 0; k < 2; ++k)
      s.particles.inv_mass[k] = s.particles.inv_inertia[k] = 0.0;
  }

  /// A bond between the two disks (touching) at hydrate state `h`, β = 0.8.
  BondParameters bond_at(const HydrateState &h)
  {
    return bond_parameters(bond_geometry(R, R, 0.8, 0.0), hydrate_properties_eq5(h));
  }

  /// Two touching kinematic disks joined by a bond with parameters p; dt = 1 µs.
  DemSystem bonded_pair(const BondParameters &p)
  {
    DemSystem s = two_disks(0.0);
    make_kinematic(s);
    s.add_bond(0, 1, p, R, 0.0);
    s.dt = 1e-6;
    return s;
  }

  /// Eq 4a/4b by hand (the reference for the engine's breakage).
  double eq4_shape(double Fn, double Rt, double Rc)
  {
    return (Fn + Rt) * std::pow(std::log((Rc + Rt) / (Fn + Rt)), 0.59);
  }
} // namespace

// Two equal disks meet head on at ±v with a linear spring and no damping: the
// exact solution conserves E = KE + kn δ²/2 and leaves with restitution 1.
// Tolerance 1e-6: velocity Verlet's energy error is O((ω dt)²) ≈ 4e-7 at
// dt = T_contact/5000, the force being continuous at first touch.
TEST(DemEngine, TwoDiskNormalImpactConservesEnergyWithoutDamping)
{
  DemSystem    s    = two_disks(1e-6);
  const double v    = 0.05;
  s.particles.vx[0] = v, s.particles.vx[1] = -v;
  const double m = s.particles.mass[0], meff = 0.5 * m;
  const double T       = M_PI * std::sqrt(meff / s.contact.kn); // contact duration
  s.dt                 = T / 5000;
  const double E0      = s.kinetic_energy();
  double       max_err = 0;
  bool         touched = false;
  for (int n = 0; n < 100000; ++n)
    {
      s.step();
      const double d = s.overlap(0, 1);
      const double E = s.kinetic_energy() + (d > 0 ? 0.5 * s.contact.kn * d * d : 0.0);
      max_err        = std::max(max_err, std::abs(E / E0 - 1));
      touched        = touched || d > 0;
      if (touched && d < -1e-6)
        break;
    }
  ASSERT_TRUE(touched);
  EXPECT_LT(max_err, 1e-6);
  EXPECT_NEAR(s.particles.vx[1] / v, 1.0, 1e-6) << "restitution 1";
  EXPECT_NEAR(s.particles.vx[0] / -v, 1.0, 1e-6);
  EXPECT_EQ(s.particles.vy[0], 0.0);
}

// Pulling a bonded pair apart at constant speed: Fn = −Kn·opening (Eq 1a with
// Kn = B E_MH / t by hand) until Fn reaches −Rtb = −B σtMH; the bond must break in
// tension within one step's force increment of Rtb, and be recorded once.
TEST(DemEngine, BondPulledApartBreaksAtRtbThroughTheEngine)
{
  const HydrateState   h{10e6, 1.0, 900.0};
  const BondParameters p = bond_at(h);
  DemSystem            s = bonded_pair(p);
  // Hand values: β = 0.8, R̄ = R, B = 0.8 R; A_b = R²(2β − β√(1−β²/4) − 2 asin(β/2)).
  const double B = 0.8 * R, Ab = R * R * (1.6 - 0.8 * std::sqrt(0.84) - 2 * std::asin(0.4));
  const double E = hydrate_properties_eq5(h).E, sigma_t = hydrate_properties_eq5(h).sigma_t;
  const double Kn = B * E / (Ab / B), Rtb = B * sigma_t;
  const double v    = 1e-3; // opening speed of disk 1 [m/s]
  const double dF   = Kn * v * s.dt;
  s.particles.vx[1] = v;
  double last_Fn    = 0;
  int    n          = 0;
  for (; n < 1000000 && s.bonds.state[0].intact; ++n)
    {
      last_Fn = s.bonds.state[0].Fn;
      s.step();
      if (s.bonds.state[0].intact)
        {
          EXPECT_NEAR(s.bonds.state[0].Fn, Kn * s.overlap(0, 1), 1e-6 * Rtb) << "Eq 1a, u0 = 0";
        }
    }
  ASSERT_FALSE(s.bonds.state[0].intact);
  EXPECT_EQ(s.bonds.mode[0], BreakMode::tension);
  EXPECT_GT(last_Fn, -Rtb);
  EXPECT_LE(last_Fn - dF, -Rtb * (1 - 1e-9)) << "breaks at the first step beyond Rtb";
  ASSERT_EQ(s.bonds.breaks.size(), 1u);
  EXPECT_NEAR(s.bonds.breaks[0].x, 0.5 * (s.particles.x[0] + s.particles.x[1]), 1e-6);
  EXPECT_EQ(s.bonds.intact, 0u);
  // Broken bonds never re-form: pushing back together gives only the grain contact.
  s.particles.vx[1] = -v;
  s.run(3000);
  EXPECT_FALSE(s.bonds.state[0].intact);
  EXPECT_EQ(s.bonds.state[0].Fn, 0.0);
}

// Shearing and rolling a bonded pair: the bond must survive while
// M²/Rrb0² + Fs²/Rsb0² < 1 (Eq 3 with Eq 4a, B × Eq 4b evaluated by hand at the
// current Fn) and break in shear mode at the first step that crosses it; the last
// intact state must lie within 1 % of the ellipse (per-step increments are ~0.1 %).
TEST(DemEngine, BondBreaksInShearOnTheEq3Ellipse)
{
  const BondParameters p = bond_at({5e6, 1.0, 900.0});
  DemSystem            s = bonded_pair(p);
  // Tangential motion of disk 1 plus opposite spins (a relative rotation that
  // adds no tangential slip at the contact): both Fs and M grow.
  s.particles.vy[1]    = 1e-4;
  s.particles.omega[0] = 0.25;
  s.particles.omega[1] = -0.25;
  const double Rt = p.R_tb, Rc = p.R_cb, B = p.width;
  double       last_f = 0;
  for (int n = 0; n < 2000000 && s.bonds.state[0].intact; ++n)
    {
      const BondState b = s.bonds.state[0];
      if (n > 0)
        {
          const double Rs0 = 1.38 * 0.38 * eq4_shape(b.Fn, Rt, Rc);
          const double Rr0 = B * 1.366 * 0.741 * eq4_shape(b.Fn, Rt, Rc);
          last_f           = b.M * b.M / (Rr0 * Rr0) + b.Fs * b.Fs / (Rs0 * Rs0);
          ASSERT_LT(last_f, 1.0) << "intact bond outside the Eq 3 ellipse at step " << n;
        }
      s.step();
    }
  ASSERT_FALSE(s.bonds.state[0].intact);
  EXPECT_EQ(s.bonds.mode[0], BreakMode::shear);
  EXPECT_GT(last_f, 0.99);
}

// §4.1: bonds formed at σw = 4 MPa are switched to the test's σw. Stiffness and
// strength change, the stored force stays bit for bit, and later increments use
// the new Kn (tolerance 1e-9: one multiplication's round-off).
TEST(DemEngine, BondSurvivesTheSigmaWSwitchWithItsStoredForce)
{
  const BondParameters p4 = bond_at({4e6, 1.0, 900.0}), p20 = bond_at({20e6, 1.0, 900.0});
  DemSystem            s = bonded_pair(p4);
  s.particles.vx[1]      = -1e-3; // compress by 1 µm per 1000 steps
  s.run(1000);
  const double Fn4 = s.bonds.state[0].Fn, un = s.overlap(0, 1);
  ASSERT_GT(Fn4, 0.0);
  EXPECT_NEAR(Fn4, p4.kn * un, 1e-9 * Fn4);
  s.particles.vx[1] = 0;
  s.bonds.params[0] = p20; // the switch
  s.run(10);
  EXPECT_TRUE(s.bonds.state[0].intact);
  EXPECT_EQ(s.bonds.state[0].Fn, Fn4) << "stored force kept";
  s.particles.vx[1] = -1e-3;
  s.run(1000);
  const double dun = s.overlap(0, 1) - un;
  EXPECT_NEAR(s.bonds.state[0].Fn - Fn4, p20.kn * dun, 1e-9 * p20.kn * dun);
  EXPECT_GT(p20.kn, p4.kn);
}

// The Verlet list keeps the shear history of surviving pairs across rebuilds:
// a sliding contact keeps its Coulomb-limited force when the list is rebuilt.
TEST(DemEngine, ShearHistorySurvivesNeighbourRebuilds)
{
  DemSystem s = two_disks(-1e-5); // overlapping by 10 µm
  make_kinematic(s);
  s.dt              = 1e-6;
  s.particles.vy[1] = 1e-3;
  s.run(200);
  const double fs = s.pairs.fs[0];
  ASSERT_NE(fs, 0.0);
  const auto rebuilds = s.rebuilds;
  s.refresh(); // forced rebuild
  EXPECT_GT(s.rebuilds, rebuilds);
  ASSERT_EQ(s.pairs.size(), 1u);
  EXPECT_EQ(s.pairs.fs[0], fs);
  EXPECT_LE(std::abs(fs), s.contact.mu * s.pairs.fn[0] * (1 + 1e-12)) << "Coulomb cap";
}

// breakage_test() skips pow/log for points far inside the envelope (a lower
// bound of Eq 4's shape). Its verdict must equal Eq 3–4 evaluated by hand on
// 200 000 random states, most of them near the ellipse (λ ∈ [0.3, 1.3]); points
// within 1e-9 of the ellipse are skipped (round-off decides them either way).
TEST(DemEngine, BreakageFastPathAgreesWithEq3Everywhere)
{
  const BondParameters p       = bond_at({5e6, 1.0, 900.0});
  std::uint64_t        state   = 12345;
  auto                 uniform = [&]() { // SplitMix64, as the engine's generator
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z               = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z               = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  int checked = 0;
  for (int n = 0; n < 200000; ++n)
    {
      const double Fn  = -p.R_tb + (p.R_cb + p.R_tb) * uniform();
      const double Rs0 = 1.38 * 0.38 * eq4_shape(Fn, p.R_tb, p.R_cb);
      const double Rr0 = p.width * 1.366 * 0.741 * eq4_shape(Fn, p.R_tb, p.R_cb);
      const double lam = 0.3 + 1.0 * uniform(), ang = 2 * M_PI * uniform();
      const double Fs = lam * Rs0 * std::cos(ang), M = lam * Rr0 * std::sin(ang);
      const double f = Fs * Fs / (Rs0 * Rs0) + M * M / (Rr0 * Rr0);
      if (std::abs(f - 1) < 1e-9 || Fn <= -p.R_tb || Fn >= p.R_cb)
        continue;
      ++checked;
      ASSERT_EQ(breakage_test(p, Fn, Fs, M), f >= 1 ? BreakMode::shear : BreakMode::none)
          << "Fn " << Fn << " Fs " << Fs << " M " << M;
    }
  EXPECT_GT(checked, 190000);
}

// A step recomputes every disk's force, also of the disks that have no pair at
// all: a long run of them before the first touching pair must get a zero force
// and no second kick from the last step's force (a pair loop that zeroes the
// accumulators just ahead of itself and kicks the disks it has passed — a
// variant measured for issue 12 — got this wrong, and this test failed on it).
// Disks 0..599 are isolated; disk 0 carries a force of 1 N/m set by hand after
// refresh(), so one undamped step must give it exactly v = (dt/2)·1/m (the
// first half kick only) and leave its force at zero. Exact: the same operations.
TEST(DemEngine, DisksWithoutPairsGetAZeroForceAndNoSecondKick)
{
  DemSystem s;
  s.damping        = 0.0;
  s.cell.walls.pos = {-100.0, 100.0, -1.0, 1.0};
  for (int k = 0; k < 600; ++k)
    s.particles.add(-90.0 + 0.1 * k, 0.0, R, rho);
  s.particles.add(50.0, 0.0, R, rho);
  s.particles.add(50.0 + 1.9 * R, 0.0, R, rho); // overlapping: one touching pair
  s.dt = 1e-6;
  s.refresh();
  ASSERT_EQ(s.touching_pairs(), 1u);
  s.particles.fx[0] = 1.0;
  s.step();
  EXPECT_EQ(s.particles.fx[0], 0.0);
  EXPECT_EQ(s.particles.vx[0], 0.5 * s.dt * 1.0 * s.particles.inv_mass[0]);
  EXPECT_GT(s.particles.fx[601], 0.0); // the pair pushes 601 right
  EXPECT_EQ(s.particles.fx[600], -s.particles.fx[601]);
}
