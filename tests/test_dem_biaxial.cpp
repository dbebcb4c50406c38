// The biaxial procedure on small samples: servo control, Love–Weber vs walls,
// bitwise determinism, and the paper's σw effect on peak strength (§5.1).
#include "micro/biaxial_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace mhbs::micro;

namespace
{
  /// A small bonded sample sheared to a few percent: seconds, not minutes. These
  /// tests check other things than the rate: they keep the fast, rate-inflated
  /// loading of the earlier default (1 s⁻¹, no pauses).
  BiaxialSpec small_spec(std::size_t particles, double max_strain)
  {
    BiaxialSpec s;
    s.sample.particles = particles;
    s.sample.seed      = 7;
    s.max_strain       = max_strain;
    s.strain_rate      = 1.0;
    s.pause_on_break   = false;
    s.curve_points     = 100;
    s.S_MH             = 0.4;
    return s;
  }

  bool bitwise_equal(const std::vector<CurvePoint> &a, const std::vector<CurvePoint> &b)
  {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(CurvePoint)) == 0;
  }
} // namespace

// Love–Weber over the contacts (with the walls' half branches) must equal the
// stress from the wall forces at equilibrium. 2 %: the residual unbalanced force
// at the consolidation tolerance (ufr < 1 %) bounds the mismatch.
TEST(DemBiaxial, LoveWeberEqualsWallStressAtEquilibrium)
{
  BiaxialTest test(small_spec(300, 0.01));
  test.prepare();
  const auto &sys = test.prepared();
  const auto  lw = sys.love_weber_stress(), w = sys.cell.walls.stress();
  EXPECT_NEAR(w.xx, 0.2e6, 0.2e6 * 0.005 * 1.01) << "consolidated to 0.2 MPa";
  EXPECT_NEAR(lw.xx / w.xx, 1.0, 0.02);
  EXPECT_NEAR(lw.yy / w.yy, 1.0, 0.02);
  EXPECT_LT(std::abs(lw.xy), 0.02 * w.xx);
  // And after consolidation to σ3' at the start of shearing.
  const auto r = test.shear({10e6, 1.0, 900.0}, 1e6);
  EXPECT_NEAR(r.curve.front().sxx_lw / r.curve.front().sxx, 1.0, 0.02);
  EXPECT_NEAR(r.curve.front().syy_lw / r.curve.front().syy, 1.0, 0.02);
}

// The servo-controlled lateral walls hold σ3' within 1 % at every curve point
// during shear of a bonded sample (brittle breaks included): the requirement of
// a constant-confinement biaxial test.
TEST(DemBiaxial, ServoHoldsSigma3WithinOnePercentDuringShear)
{
  BiaxialTest test(small_spec(300, 0.05));
  test.prepare();
  const auto r = test.shear({20e6, 1.0, 900.0}, 1e6);
  ASSERT_GT(r.curve.size(), 50u);
  for (const auto &c : r.curve)
    EXPECT_NEAR(c.sxx / 1e6, 1.0, 0.01) << "at axial strain " << c.eps_a;
  EXPECT_LT(r.sigma3_max_deviation, 0.01);
}

// Same seed → bitwise the same curve; 1 and 2 threads → bitwise the same curve
// (per-pair forces, then a per-particle gather in pair order). All loops run
// in parallel here (parallel_min_items = 0), small as the sample is.
TEST(DemBiaxial, BitwiseDeterministicForSeedAndThreadCount)
{
  auto run = [](int threads, std::uint64_t seed) {
    BiaxialSpec s        = small_spec(200, 0.01);
    s.threads            = threads;
    s.parallel_min_items = 0; // parallel loops even on this small sample
    s.sample.seed        = seed;
    BiaxialTest t(s);
    t.prepare();
    return t.shear({5e6, 1.0, 900.0}, 1e6);
  };
  const auto a = run(1, 3), b = run(1, 3), c = run(2, 3), d = run(1, 4);
  EXPECT_TRUE(bitwise_equal(a.curve, b.curve)) << "same seed twice";
  EXPECT_TRUE(bitwise_equal(a.curve, c.curve)) << "1 vs 2 threads";
  EXPECT_EQ(a.breaks.size(), c.breaks.size());
  EXPECT_EQ(a.contact_updates, c.contact_updates);
  EXPECT_FALSE(bitwise_equal(a.curve, d.curve)) << "another seed, another sample";
}

// The paper's finding 1 (§5.1): on the same bonded sample, a higher backpressure
// gives a higher peak deviator stress t; also (Fig 11) more bonds stay intact.
// No numeric tolerance: a strict inequality between two runs of one sample, whose
// bond strength differs by a factor 2.7 (σtMH 3.87 vs 10.62 MPa).
TEST(DemBiaxial, HigherPeakAtTwentyThanAtFiveMPaBackpressure)
{
  BiaxialTest test(small_spec(500, 0.04));
  test.prepare();
  EXPECT_GT(test.prepared().bonds.size(), 400u);
  EXPECT_NEAR(test.S_MH(), 0.4, 1e-9);
  const auto r5  = test.shear({5e6, 1.0, 900.0}, 1e6);
  const auto r20 = test.shear({20e6, 1.0, 900.0}, 1e6);
  EXPECT_GT(r20.peak_t, r5.peak_t);
  EXPECT_GT(r20.intact_bond_fraction_end, r5.intact_bond_fraction_end);
  EXPECT_EQ(r5.bonds_formed, r20.bonds_formed);
}

// StepResponse on a synthetic record with hand-computed answers (issue 11 §2).
// Steps h = 0.25 (exact binary fractions), q = 0, 3, 5, 2, 6, 9, 4, 1: the peak
// is 9, half of it 4.5 is first crossed between (0.25, 3) and (0.5, 5) — before
// the dip to 2, not on the rise after it — at 0.25 + 0.25·(4.5 − 3)/(5 − 3) =
// 0.4375: E50 = 4.5/0.4375. Secant at 0.625, between (0.5, 5) and (0.75, 2):
// q = 3.5, 3.5/0.625 = 5.6. Tangent over [0.75, 1.25]: the points (0.75, 2),
// (1, 6), (1.25, 9), least-squares slope (−0.25·(2 − 17/3) + 0.25·(9 − 17/3)) /
// (2·0.25²) = 14. The records below half the running maximum are dropped.
TEST(DemBiaxial, StepResponseHalfPeakSecantAndTangentOnASyntheticCurve)
{
  StepResponse r(0.0, 0.0, 0.625, 0.75, 1.25);
  const double q[] = {3, 5, 2, 6, 9, 4, 1};
  for (int k = 0; k < 7; ++k)
    r.add(0.25 * (k + 1), q[k]);
  EXPECT_EQ(r.peak_q(), 9.0);
  EXPECT_EQ(r.strain_at_peak(), 1.25);
  EXPECT_NEAR(r.E50(), 4.5 / 0.4375, 1e-14 * r.E50());
  EXPECT_NEAR(r.secant(), 5.6, 1e-14);
  EXPECT_NEAR(r.tangent(), 14.0, 1e-13);
  EXPECT_EQ(r.stored(), 3u) << "records 5, 6, 9 (>= 4.5); 3 dropped";
  EXPECT_EQ(r.max_stored(), 3u);

  // Relative to a start (eps0, q0) ≠ 0: the same curve shifted gives the same moduli.
  StepResponse s(0.5, 1e6, 0.625, 0.75, 1.25);
  for (int k = 0; k < 7; ++k)
    s.add(0.5 + 0.25 * (k + 1), 1e6 + q[k]);
  EXPECT_NEAR(s.E50(), 4.5 / 0.4375, 1e-9 * r.E50());
  EXPECT_NEAR(s.secant(), 5.6, 1e-9);
  // A curve that never rises: no E50.
  StepResponse flat(0.0, 1.0, 0.1, 0.0, 0.2);
  flat.add(0.1, 0.5);
  EXPECT_EQ(flat.E50(), 0.0);
}

// The tangent's spread over its window, by hand: q = ε up to ε = 1/2, then slope
// 3, sampled at ε = k/8 over the window [0, 1]. Halves: 0 … 3/8 (slope 1) and
// 1/2 … 1 (slope 3); the whole window: Σ(ε − ε̄)(q − q̄) / Σ(ε − ε̄)² = (15/8) /
// (15/16) = 2, so the spread |1 − 3| / 2 = 1. A straight q has spread 0.
TEST(DemBiaxial, TangentSpreadComparesTheWindowHalvesOnASyntheticCurve)
{
  StepResponse kinked(0.0, 0.0, 0.5, 0.0, 1.0), straight(0.0, 0.0, 0.5, 0.0, 1.0), sparse(0.0, 0.0, 0.5, 0.0, 1.0);
  for (int k = 0; k <= 8; ++k)
    {
      const double e = k / 8.0;
      kinked.add(e, e < 0.5 ? e : 0.5 + 3 * (e - 0.5));
      straight.add(e, 7 * e);
    }
  EXPECT_NEAR(kinked.tangent(), 2.0, 1e-14);
  EXPECT_NEAR(kinked.tangent_spread(), 1.0, 1e-14);
  EXPECT_NEAR(straight.tangent(), 7.0, 1e-14);
  EXPECT_NEAR(straight.tangent_spread(), 0.0, 1e-14);
  sparse.add(0.25, 1.0), sparse.add(0.75, 2.0); // one step per half: no spread
  EXPECT_TRUE(std::isnan(sparse.tangent_spread()));
}

// E50, the secant and the tangent are computed from every step, so two runs of
// the same sample with other curve sampling (curve_points) and another end
// strain (max_strain, both beyond the peak) give the same values: the steps up to
// the peak are the same computation (the curve points and the end strain only
// choose where to record), so the step-level moduli are bitwise equal; the test
// allows 1e-12 relative. E50 from the curve points (the old definition) differs by
// percents between these two samplings: this test fails against it.
TEST(DemBiaxial, StepLevelE50IndependentOfCurveSamplingAndEndStrain)
{
  BiaxialSpec a = small_spec(300, 0.02), b = a;
  a.curve_points = 300;
  b.max_strain   = 0.03;
  b.curve_points = 37;
  BiaxialTest ta(a), tb(b);
  ta.prepare(), tb.prepare();
  const auto ra = ta.shear({10e6, 1.0, 900.0}, 1e6), rb = tb.shear({10e6, 1.0, 900.0}, 1e6);
  ASSERT_LT(ra.axial_strain_at_peak_step, 0.02) << "the peak lies within both runs";
  EXPECT_EQ(ra.peak_t_step, rb.peak_t_step);
  EXPECT_NEAR(ra.E50, rb.E50, 1e-12 * ra.E50);
  EXPECT_NEAR(ra.E_secant, rb.E_secant, 1e-12 * ra.E_secant);
  EXPECT_NEAR(ra.E_tangent, rb.E_tangent, 1e-12 * ra.E_tangent);
  EXPECT_GT(ra.E50, 0.0);
  EXPECT_GT(std::abs(ra.E50_curve / rb.E50_curve - 1), 1e-3)
      << "the curve-point E50 depends on the sampling (else this test could not fail)";
  // The step-level peak is at least the best curve point.
  EXPECT_GE(ra.peak_t_step, ra.peak_t);
  // The consolidation damage and the rate indicators are reported.
  EXPECT_GE(ra.consolidation_broken_fraction, 0.0);
  EXPECT_LT(ra.consolidation_broken_fraction, 1.0);
  EXPECT_GT(ra.kinetic_energy_fraction_peak, 0.0);
  EXPECT_GT(ra.step_record_max, 0u);
}

// Issue 11 §1: the default loading is rate-converged. The default spec (strain
// rate, pause on bond breaks) against the same at a ten times slower rate, and the
// old default (1 s⁻¹, no pauses) against that reference, on one small sample.
// Tolerance 2 %, the issue's target: measured on this sample (README "Rate
// convergence") the default is 0.7 % above its ten times slower run (pause at
// 0.03, 0.01, 0.005 s⁻¹ and constant 0.01 s⁻¹ agree within 0.05 %), E50 is equal, and the old
// default is 7.3 % above — so the test has margin both ways, and it fails with the
// old setting as the default (checked: +8.4 % against its own ten times slower run).
// ~30 s on one core (29 s measured), nearly all of it the slow run.
TEST(DemBiaxial, DefaultLoadingIsRateConvergedOnASmallSample)
{
  BiaxialSpec base;
  base.sample.particles = 200;
  base.sample.seed      = 7;
  base.max_strain       = 0.008;
  base.curve_points     = 300;
  base.S_MH             = 0.4;
  BiaxialSpec slow = base, old = base;
  slow.strain_rate     = base.strain_rate / 10;
  slow.min_strain_rate = base.min_strain_rate / 10;
  old.strain_rate      = 1.0;
  old.pause_on_break   = false;
  old.adaptive_ufr     = 0;
  auto run             = [](const BiaxialSpec &s) {
    BiaxialTest t(s);
    t.prepare();
    return t.shear({10e6, 1.0, 900.0}, 1e6);
  };
  const auto d = run(base), r = run(slow), o = run(old);
  ASSERT_LT(r.axial_strain_at_peak_step, 0.007) << "the reference peaks within the run";
  const double tol = 0.02;
  EXPECT_NEAR(d.peak_t_step / r.peak_t_step, 1.0, tol)
      << "default " << d.peak_t_step << ", 10x slower " << r.peak_t_step;
  EXPECT_NEAR(d.E50 / r.E50, 1.0, tol);
  EXPECT_LT(d.hold_t_drop, 0.02) << "the rate indicator agrees";
  // The old default is rate-inflated beyond the tolerance: this test fails with it.
  EXPECT_GT(o.peak_t_step / r.peak_t_step - 1, tol) << "old default " << o.peak_t_step;
}

// The other loadings of the rate study (README "Rate convergence") on a tiny
// sample: an adaptive rate that never needs to slow down is the constant rate,
// bitwise; one that always does settles at its minimum (it halves every
// relax_check_steps steps, so the mean rate is just above it); strain increments
// with relaxation pause once per increment, not at the end.
TEST(DemBiaxial, AdaptiveRateAndStrainIncrementsKeepTheirBounds)
{
  auto run = [](BiaxialSpec s) {
    BiaxialTest t(s);
    t.prepare();
    return t.shear({10e6, 1.0, 900.0}, 1e6);
  };
  BiaxialSpec c = small_spec(120, 0.00225), never = c, always = c, incr = c;
  never.adaptive_ufr = 1e9, never.min_strain_rate = 0.5;
  always.adaptive_ufr = 1e-12, always.min_strain_rate = 0.25;
  incr.relax_increment = 5e-4;
  const auto rc = run(c), rn = run(never), ra = run(always), ri = run(incr);
  EXPECT_TRUE(bitwise_equal(rc.curve, rn.curve));
  EXPECT_EQ(rc.pauses, 0u);
  EXPECT_NEAR(rc.mean_strain_rate, 1.0, 0.01);
  EXPECT_GE(ra.mean_strain_rate, 0.25);
  EXPECT_LT(ra.mean_strain_rate, 0.27);
  EXPECT_GT(ra.loading_steps, 3.5 * rc.loading_steps);
  EXPECT_EQ(ri.pauses, 4u) << "after 0.05, 0.10, 0.15 and 0.20 % strain, none at the end (0.225 %)";
  EXPECT_GT(ri.relax_steps, 0u);
  EXPECT_EQ(ri.loading_steps, rc.loading_steps);
  EXPECT_NEAR(ri.curve.back().eps_a, rc.curve.back().eps_a, 1e-12);
}
