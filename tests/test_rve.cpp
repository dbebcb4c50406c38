// The periodic cell and the periodic bonded RVE as a material point (SPEC §6):
// minimum image and wrap in a sheared cell, the neighbour search through the
// images, affine and rigid motions without spurious stress, Love–Weber against
// the imposed pressure, the probed tangent, reversibility, save/restore/HDF5
// continuation and determinism. Small RVEs (300 disks): seconds per test.
#include "micro/dem/rng.h"
#include "micro/dem/sample.h"
#include "micro/input_error.h"
#include "micro/rve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <unistd.h>
#include <vector>

using namespace mhbs::micro;
using namespace mhbs::micro::dem;

namespace
{
  constexpr double rho = 2650.0;

  PeriodicCell sheared_cell()
  {
    PeriodicCell c;
    c.set_cell(1.0, 0.35, -0.1, 0.8); // a1 = (1, −0.1), a2 = (0.35, 0.8)
    return c;
  }

  /// Brute-force minimum image over the 11 × 11 nearest lattice shifts.
  void brute_branch(const PeriodicCell &c, double &dx, double &dy)
  {
    double bx = dx, by = dy, best = dx * dx + dy * dy;
    for (int k0 = -5; k0 <= 5; ++k0)
      for (int k1 = -5; k1 <= 5; ++k1)
        {
          const double x = dx - c.H[0][0] * k0 - c.H[0][1] * k1, y = dy - c.H[1][0] * k0 - c.H[1][1] * k1;
          if (x * x + y * y < best)
            best = x * x + y * y, bx = x, by = y;
        }
    dx = bx, dy = by;
  }

  RveSpec small_rve(bool bonded, std::uint64_t seed = 3)
  {
    RveSpec s;
    s.base.sample.particles = 300;
    s.base.sample.seed      = seed;
    s.base.bonded           = bonded;
    s.sigma                 = 1e6;
    return s;
  }

  /// The prepared RVEs, once per test process.
  const PeriodicRve &prepared(bool bonded)
  {
    static PeriodicRve *rve[2] = {nullptr, nullptr};
    if (!rve[bonded])
      {
        rve[bonded] = new PeriodicRve(small_rve(bonded));
        rve[bonded]->prepare();
      }
    return *rve[bonded];
  }

  /// A bonded RVE switched to σw = 10 MPa (the case of bench/rve_accuracy):
  /// stronger bonds, so a few increments of 1e-4 stay elastic.
  const PeriodicRve &prepared_10MPa()
  {
    static const PeriodicRve rve = [] {
      RveSpec s    = small_rve(true);
      s.test_state = {10e6, 1.0, 900.0};
      PeriodicRve r(s);
      r.prepare();
      return r;
    }();
    return rve;
  }

  bool same_state(const PeriodicSystem &a, const PeriodicSystem &b)
  {
    auto eq = [](const std::vector<double> &u, const std::vector<double> &v) {
      return u.size() == v.size() && std::memcmp(u.data(), v.data(), u.size() * sizeof(double)) == 0;
    };
    return eq(a.particles.x, b.particles.x) && eq(a.particles.y, b.particles.y) && eq(a.particles.vx, b.particles.vx) &&
           eq(a.particles.omega, b.particles.omega) && eq(a.pairs.fs, b.pairs.fs) && eq(a.bonds.u0, b.bonds.u0) &&
           a.steps == b.steps && std::memcmp(a.cell.H, b.cell.H, sizeof(a.cell.H)) == 0;
  }

  bool bitwise(const Matrix2 &a, const Matrix2 &b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 4) == 0; }

  Matrix2 small_increment()
  {
    Matrix2 e;
    e << 1.0e-4, 0.4e-4, 0.4e-4, -0.5e-4;
    return e;
  }
} // namespace

// Minimum image against brute force over lattice shifts, in a sheared and
// stretched cell: exact (1e-12 of the cell size, round-off of H⁻¹) for every
// separation below half the smaller perpendicular width (the guaranteed range;
// the engine checks reach < that at every rebuild); wrap lands in [0, 1)² in
// fractional coordinates and moves a point by a lattice vector only.
TEST(PeriodicCell, MinimumImageAndWrapInAShearedCell)
{
  const PeriodicCell c    = sheared_cell();
  const double       half = 0.5 * std::min(c.width_across(0), c.width_across(1));
  Rng                rng(11);
  int                checked = 0;
  for (int t = 0; t < 20000; ++t)
    {
      const double x0 = rng.uniform(-3, 3), y0 = rng.uniform(-3, 3);
      double       dx = x0, dy = y0, bx = x0, by = y0;
      c.branch(dx, dy);
      brute_branch(c, bx, by);
      if (std::hypot(bx, by) < half)
        {
          ++checked;
          EXPECT_NEAR(dx, bx, 1e-12);
          EXPECT_NEAR(dy, by, 1e-12);
        }
      double wx = x0, wy = y0;
      c.wrap(wx, wy);
      double s0, s1;
      c.fractional(wx, wy, s0, s1);
      EXPECT_GE(s0, -1e-15);
      EXPECT_LT(s0, 1.0 + 1e-15);
      EXPECT_GE(s1, -1e-15);
      EXPECT_LT(s1, 1.0 + 1e-15);
      double k0, k1;
      c.fractional(x0 - wx, y0 - wy, k0, k1);
      EXPECT_NEAR(k0, std::round(k0), 1e-12);
      EXPECT_NEAR(k1, std::round(k1), 1e-12);
    }
  EXPECT_GT(checked, 2000);
}

// The linked-cell search through the images of a sheared cell finds exactly the
// pairs a brute-force minimum-image search finds (reach r_i + r_j + skin).
TEST(PeriodicEngine, NeighbourSearchThroughShearedImagesFindsEveryPair)
{
  PeriodicSystem s;
  s.cell.set_cell(0.2, 0.06, 0.0, 0.15);
  Rng rng(5);
  for (int k = 0; k < 400; ++k)
    s.particles.add(rng.uniform(0, 0.26), rng.uniform(0, 0.15), rng.uniform(3e-3, 4.5e-3), rho);
  s.skin = 1e-3;
  s.dt   = 1e-6;
  s.refresh();
  std::size_t expected = 0;
  for (std::uint32_t a = 0; a < s.particles.size(); ++a)
    for (std::uint32_t b = a + 1; b < s.particles.size(); ++b)
      {
        double dx = s.particles.x[b] - s.particles.x[a], dy = s.particles.y[b] - s.particles.y[a];
        brute_branch(s.cell, dx, dy);
        const double reach = s.particles.r[a] + s.particles.r[b] + s.skin;
        if (dx * dx + dy * dy < reach * reach)
          {
            ++expected;
            bool found = false;
            for (std::size_t k = 0; k < s.pairs.size() && !found; ++k)
              found = s.pairs.i[k] == a && s.pairs.j[k] == b;
            EXPECT_TRUE(found) << a << " " << b;
          }
      }
  EXPECT_EQ(s.pairs.size(), expected);
  EXPECT_GT(expected, 100u);
}

// A dilute gas (no contacts) under a uniform velocity gradient (stretch and
// shear): the particles follow the affine map exactly (fractional coordinates
// fixed to round-off, 1e-12), their fluctuating velocities stay zero and the
// stress is exactly zero — no image contact appears from the deformation.
TEST(PeriodicEngine, AffineDeformationOfADiluteGasGivesZeroStress)
{
  PeriodicSystem s;
  s.cell.set_cell(0.3, 0.0, 0.0, 0.3);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      s.particles.add(0.015 + 0.03 * i, 0.015 + 0.03 * j, 4e-3, rho);
  s.dt = 1e-5;
  s.refresh();
  std::vector<double> s0(s.particles.size()), s1(s.particles.size());
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    s.cell.fractional(s.particles.x[k], s.particles.y[k], s0[k], s1[k]);
  s.cell.L[0][0] = 2.0, s.cell.L[0][1] = 5.0, s.cell.L[1][0] = -1.0, s.cell.L[1][1] = -1.5;
  s.run(2000); // 2 % stretch, 10 % shear
  EXPECT_GT(s.rebuilds, 1u);
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    {
      double a, b;
      s.cell.fractional(s.particles.x[k], s.particles.y[k], a, b);
      EXPECT_NEAR(a - std::floor(a), s0[k], 1e-12);
      EXPECT_NEAR(b - std::floor(b), s1[k], 1e-12);
      EXPECT_EQ(s.particles.vx[k], 0.0);
      EXPECT_EQ(s.particles.vy[k], 0.0);
    }
  const Stress st = s.love_weber_stress();
  EXPECT_EQ(st.xx, 0.0);
  EXPECT_EQ(st.yy, 0.0);
  EXPECT_EQ(st.xy, 0.0);
}

// Rigid rotation of an unbonded packing at 1 MPa by 0.02 rad (L = W): the
// stress must rotate with it, σ = R σ0 Rᵀ, with no change of the invariants.
// Tolerance 1 % of σ': the only spurious slip is the contact law's w·overlap
// (overlap/d ≈ 1e-3) and the explicit map's O(θ²/N) stretch; relaxation to
// ufr < 2e-4 leaves < 0.1 % noise.
TEST(PeriodicRve, RigidRotationOfAnUnbondedPackingChangesNoStress)
{
  PeriodicRve   rve   = prepared(false);
  const Matrix2 s0    = rve.stress();
  auto         &sys   = rve.system();
  const double  theta = 0.02, w = 2.0; // rad, rad/s
  const auto    n  = static_cast<std::uint64_t>(std::ceil(theta / (w * sys.dt)));
  sys.cell.L[0][1] = -theta / (n * sys.dt), sys.cell.L[1][0] = theta / (n * sys.dt);
  sys.run(n);
  const Matrix2   s1 = rve.apply_strain_increment(Matrix2::Zero()); // relax at rest
  Eigen::Matrix2d R;
  R << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
  const Matrix2 expected = R * s0 * R.transpose();
  EXPECT_LT((s1 - expected).cwiseAbs().maxCoeff(), 0.01 * 1e6) << s0 << "\n" << s1;
}

// The periodic cell consolidated to σ' = 1 MPa: Love–Weber within 2 % of the
// imposed pressure on both axes (the servo tolerance is 0.2 %, ufr < 2e-4), shear
// stress below 2 % of it. Then an isotropic compression of the bonded RVE gives
// a symmetric stress increment with Δσxx ≈ Δσyy (15 %: the fabric of 300 disks
// is not exactly isotropic).
TEST(PeriodicRve, LoveWeberEqualsImposedPressureAndIsotropicCompressionIsIsotropic)
{
  PeriodicRve   rve = prepared(true);
  const Matrix2 s0  = rve.stress();
  EXPECT_NEAR(s0(0, 0), 1e6, 2e4);
  EXPECT_NEAR(s0(1, 1), 1e6, 2e4);
  EXPECT_LT(std::abs(s0(0, 1)), 2e4);
  EXPECT_GT(rve.system().bonds.size(), 100u);
  const Matrix2 s1 = rve.apply_strain_increment(Matrix2::Identity() * 2e-4);
  const Matrix2 ds = s1 - s0;
  EXPECT_GT(ds(0, 0), 0);
  EXPECT_GT(ds(1, 1), 0);
  EXPECT_NEAR(ds(0, 0), ds(1, 1), 0.15 * 0.5 * (ds(0, 0) + ds(1, 1))) << ds;
  EXPECT_LT(std::abs(ds(0, 1)), 0.1 * ds(0, 0)); // coaxial: isotropic compression adds no shear
}

// An anisotropic consolidation target (the adaptive model starts an RVE at a
// Gauss point's stress): from the prepared isotropic 1 MPa state to σxx = 1.5,
// σyy = 1 MPa, σxy = 0, then to a target with shear. Each ends converged (fewer
// steps than the cap) within the stress tolerance, with L = 0, and the cell has
// deformed accordingly (shorter along x than along y; sheared for σxy ≠ 0).
TEST(ConsolidateCell, AnisotropicTargetIsReachedWithinTheStressTolerance)
{
  const PeriodicRve  &rve  = prepared(true);
  const RveSpec      &spec = rve.spec();
  PeriodicSystem      sys  = rve.system();
  const double        H00 = sys.cell.H[0][0], H11 = sys.cell.H[1][1], tol = spec.stress_tolerance;
  const std::uint64_t cap = spec.max_relax_steps;
  auto                run = [&](double sxx, double syy, double sxy) {
    Matrix2 target;
    target << sxx, sxy, sxy, syy;
    const std::uint64_t n =
        consolidate_cell(sys, target, spec.servo_gain, spec.servo_max_rate, tol, spec.ufr_tolerance * 10, cap);
    EXPECT_LT(n, cap);
    const Matrix2 s = stress_matrix(sys);
    std::printf("consolidate_cell to (%.3g, %.3g, %.3g): %llu steps, sigma = (%.4g, %.4g, %.4g)\n", sxx, syy, sxy,
                               static_cast<unsigned long long>(n), s(0, 0), s(1, 1), s(0, 1));
    EXPECT_LT(std::abs(s(0, 0) / sxx - 1), tol) << s;
    EXPECT_LT(std::abs(s(1, 1) / syy - 1), tol) << s;
    EXPECT_LT(std::abs(s(0, 1) - sxy), tol * 0.5 * (sxx + syy)) << s;
    EXPECT_EQ(sys.cell.L[0][0], 0.0);
    EXPECT_EQ(sys.cell.L[0][1], 0.0);
  };
  run(1.5e6, 1.0e6, 0.0);
  EXPECT_LT(sys.cell.H[0][0] / H00, sys.cell.H[1][1] / H11);
  const double shear0 = sys.cell.H[0][1] + sys.cell.H[1][0];
  run(1.2e6, 1.0e6, 0.15e6);
  // Compression-positive σxy > 0 needs a negative engineering shear strain.
  EXPECT_LT(sys.cell.H[0][1] + sys.cell.H[1][0], shear0);
  EXPECT_THROW(consolidate_cell(sys, Matrix2::Zero(), 0.5, 5, tol, 1e-3, 10), std::invalid_argument);
}

// The probed tangent of the bonded RVE (three Mandel probes of 1e-4): symmetric
// within 5 % of its largest entry (an elastic bonded network has a symmetric
// stiffness; the rest is the relaxation tolerance and frictional contacts),
// positive definite, and the state is left exactly as it was.
TEST(PeriodicRve, ProbedTangentIsSymmetricAndPositiveDefinite)
{
  PeriodicRve    rve    = prepared(true);
  const auto     before = rve.save();
  const Tangent3 C      = rve.tangent();
  EXPECT_TRUE(same_state(before.sys, rve.system()));
  const double asym = (C - C.transpose()).cwiseAbs().maxCoeff() / C.cwiseAbs().maxCoeff();
  EXPECT_LT(asym, 0.05) << C;
  const Eigen::SelfAdjointEigenSolver<Tangent3> eig(0.5 * (C + C.transpose()));
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << C;
  std::printf("tangent [Pa]:\n%.4e %.4e %.4e\n%.4e %.4e %.4e\n%.4e %.4e %.4e\nasymmetry %.3f\n", C(0, 0), C(0, 1),
              C(0, 2), C(1, 0), C(1, 1), C(1, 2), C(2, 0), C(2, 1), C(2, 2), asym);
}

// A small strain increment and its reverse return the stress: bonded, no bond
// breaks, elastic. Tolerance 3 % of the stress change of the increment
// (frictional slip at the few unbonded contacts and the relaxation tolerance).
TEST(PeriodicRve, SmallIncrementAndItsReverseReturnTheStress)
{
  PeriodicRve       rve    = prepared(true);
  const Matrix2     s0     = rve.stress();
  const std::size_t intact = rve.system().bonds.intact;
  const Matrix2     s1     = rve.apply_strain_increment(small_increment());
  const auto        cost   = rve.last_increment();
  const Matrix2     s2     = rve.apply_strain_increment(-small_increment());
  EXPECT_EQ(rve.system().bonds.intact, intact);
  const double change = (s1 - s0).cwiseAbs().maxCoeff();
  EXPECT_GT(change, 1e4);
  EXPECT_LT((s2 - s0).cwiseAbs().maxCoeff(), 0.03 * change) << s0 << "\n" << s1 << "\n" << s2;
  EXPECT_TRUE(cost.converged);
  EXPECT_LT(cost.inertial_number, 1e-2);
  std::printf("increment: %llu loading + %llu relaxation steps, %llu contact updates, %llu rebuilds, I = %.2e\n",
              (unsigned long long)cost.loading_steps, (unsigned long long)cost.relax_steps,
              (unsigned long long)cost.contact_updates, (unsigned long long)cost.rebuilds, cost.inertial_number);
}

// save()/restore() and commit()/rollback() continue bitwise identically.
TEST(PeriodicRve, SaveRestoreAndRollbackContinueBitwise)
{
  PeriodicRve rve   = prepared(true);
  const auto  saved = rve.save();
  rve.commit();
  const Matrix2 a       = rve.apply_strain_increment(small_increment());
  const auto    after_a = rve.save();
  rve.restore(saved);
  const Matrix2 b = rve.apply_strain_increment(small_increment());
  EXPECT_TRUE(bitwise(a, b));
  EXPECT_TRUE(same_state(after_a.sys, rve.system()));
  rve.rollback();
  EXPECT_TRUE(same_state(saved.sys, rve.system()));
  const Matrix2 c = rve.apply_strain_increment(small_increment());
  EXPECT_TRUE(bitwise(a, c));
}

// The HDF5 state file round trip: a read state continues bitwise like the
// original (after some steps, so the neighbour reference is not trivial).
TEST(PeriodicRve, Hdf5RoundTripContinuesBitwise)
{
  PeriodicRve rve = prepared(true);
  rve.apply_strain_increment(small_increment());
  const std::string path = ::testing::TempDir() + "rve_state.h5";
  rve.write(path);
  PeriodicRve copy(small_rve(true));
  copy.read(path);
  EXPECT_TRUE(same_state(rve.system(), copy.system()));
  EXPECT_EQ(rve.beta(), copy.beta());
  const Matrix2 a = rve.apply_strain_increment(small_increment());
  const Matrix2 b = copy.apply_strain_increment(small_increment());
  EXPECT_TRUE(bitwise(a, b));
  EXPECT_TRUE(same_state(rve.system(), copy.system()));
  std::remove(path.c_str());
}

// Same seed twice → bitwise the same prepared stress and increment.
TEST(PeriodicRve, SameSeedTwiceGivesBitwiseSameStress)
{
  PeriodicRve a(small_rve(true, 9)), b(small_rve(true, 9));
  a.prepare(), b.prepare();
  EXPECT_TRUE(bitwise(a.stress(), b.stress()));
  EXPECT_TRUE(bitwise(a.apply_strain_increment(small_increment()), b.apply_strain_increment(small_increment())));
}

namespace
{
  /// Stress after each of `n` axial increments Δεyy = 1e-4 (εxx = εxy = 0).
  std::vector<Matrix2> axial_path(const PeriodicRve &prepared, const RveSpec &spec, int n, std::size_t &breaks)
  {
    PeriodicRve rve(spec, prepared);
    Matrix2     e = Matrix2::Zero();
    e(1, 1)       = 1e-4;
    std::vector<Matrix2> path{rve.stress()};
    breaks = 0;
    for (int k = 0; k < n; ++k)
      {
        path.push_back(rve.apply_strain_increment(e));
        breaks += rve.last_increment().breaks;
      }
    return path;
  }

  /// max_k ‖Δσ_k − Δσ_k,ref‖ / ‖Δσ_n,ref‖ (bench/rve_accuracy's e_dsig).
  double path_error(const std::vector<Matrix2> &p, const std::vector<Matrix2> &ref)
  {
    double e = 0;
    for (std::size_t k = 1; k < p.size(); ++k)
      e = std::max(e, ((p[k] - p[0]) - (ref[k] - ref[0])).norm() / (ref.back() - ref[0]).norm());
    return e;
  }
} // namespace

// The coarse version of bench/rve_accuracy's reference check: on a short
// elastic path (three axial increments of 1e-4, lateral strain 0, no bond
// breaks) the default settings stay within 0.05 % of the stress change of a slow,
// tight reference (ε̇ = 0.03 /s, ufr < 1e-7). The bench measures ≤ 0.01 % for
// the defaults on the elastic part of its path (400 disks, three seeds); 0.05 %
// leaves room for this other sample (300 disks) and still fails a setting that
// loads ~300× faster and stops after one check window (the negative control,
// ≈ 0.15 %). Beyond the first bond break the path is not a continuous function
// of the settings (README), so the check stays on the elastic part.
TEST(PeriodicRve, DefaultsStayWithinTheirErrorOfASlowTightReference)
{
  const PeriodicRve &rve = prepared_10MPa();
  RveSpec            ref = rve.spec();
  ref.relax_rule         = RelaxRule::unbalanced_force;
  ref.ufr_tolerance      = 1e-7;
  ref.strain_rate        = 0.03;
  ref.pause_on_break     = false;
  ref.max_relax_steps    = 2000000;
  std::size_t breaks_ref = 0, breaks = 0, breaks_bad = 0;
  const auto  reference = axial_path(rve, ref, 3, breaks_ref);
  ASSERT_EQ(breaks_ref, 0u); // an elastic path: the reference is well defined
  const auto   def = axial_path(rve, rve.spec(), 3, breaks);
  const double e   = path_error(def, reference);
  RveSpec      bad = rve.spec();
  bad.strain_rate = 100, bad.relax_rule = RelaxRule::stress_change, bad.stress_change_tolerance = 0.9;
  bad.pause_on_break = false;
  const double e_bad = path_error(axial_path(rve, bad, 3, breaks_bad), reference);
  std::printf("short path: defaults %.3g %%, negative control %.3g %% of the stress change\n", 100 * e, 100 * e_bad);
  EXPECT_EQ(breaks, 0u);
  EXPECT_LT(e, 5e-4);
  EXPECT_GT(e_bad, 5e-4);
}

// Mixed control (axial strain imposed, σxx held, σxy = 0): after every increment
// of a short biaxial path σxx is within the stress tolerance of its target and
// σxy below it (× σ3'), the relaxation has converged, and the deviator grows.
TEST(PeriodicRve, MixedIncrementHoldsTheLateralStress)
{
  PeriodicRve  rve    = prepared_10MPa();
  const double sigma3 = 1e6, tol = rve.spec().stress_tolerance;
  double       q = 0;
  for (int k = 0; k < 4; ++k)
    {
      const Matrix2 s = rve.apply_mixed_increment(2e-4, sigma3);
      EXPECT_TRUE(rve.last_increment().converged);
      EXPECT_LT(std::abs(s(0, 0) / sigma3 - 1), tol) << s;
      EXPECT_LT(std::abs(s(0, 1)), tol * sigma3) << s;
      EXPECT_GT(s(1, 1) - s(0, 0), q) << s;
      q = s(1, 1) - s(0, 0);
    }
  EXPECT_GT(q, 0.3e6);
  EXPECT_THROW(rve.apply_mixed_increment(1e-4, 0.0), mhbs::InputError);
}

// Closed form of the mixed increment in the elastic range: holding σxx and σxy
// is strain control with the lateral strains eliminated (static condensation
// of the probed tangent C, Mandel xx, yy, √2 xy): with r = (xx, xy),
//   Δε_r = C_rr⁻¹ (Δσ_r − C_r,yy Δεyy),  Δσyy = C_yy,yy Δεyy + C_yy,r Δε_r,
// Δσ_xx = 0 and Δσ_xy = −σxy,0 (the servo's targets). The measured Δσyy and the
// cell's lateral strain agree with it within 3 % of Δσyy and 5 % of Δεyy: C
// is a forward difference over the same 1e-4 and frictional contacts make the
// response slightly path dependent (the probed tangent itself is symmetric only
// to 5 %, test above).
TEST(PeriodicRve, MixedIncrementEqualsTheCondensedTangent)
{
  PeriodicRve    rve = prepared(true);
  const Tangent3 C   = rve.tangent();
  const Matrix2  s0  = rve.stress();
  const double   H00 = rve.system().cell.H[0][0], H01 = rve.system().cell.H[0][1];
  const double   H10 = rve.system().cell.H[1][0], H11 = rve.system().cell.H[1][1];
  const double   de = 1e-4;
  const Matrix2  s1 = rve.apply_mixed_increment(de, s0(0, 0));
  EXPECT_EQ(rve.last_increment().breaks, 0u);
  Eigen::Matrix2d Crr;
  Crr << C(0, 0), C(0, 2), C(2, 0), C(2, 2);
  const Eigen::Vector2d dsr(0.0, -std::sqrt(2.0) * s0(0, 1));
  const Eigen::Vector2d der       = Crr.inverse() * (dsr - Eigen::Vector2d(C(0, 1), C(2, 1)) * de);
  const double          dsyy_pred = C(1, 1) * de + C(1, 0) * der[0] + C(1, 2) * der[1];
  // Measured strain, compression positive: −sym(ΔH H0⁻¹) to first order.
  Eigen::Matrix2d H0, H1;
  H0 << H00, H01, H10, H11;
  const auto &h = rve.system().cell.H;
  H1 << h[0][0], h[0][1], h[1][0], h[1][1];
  const Eigen::Matrix2d F = (H1 - H0) * H0.inverse(), eps = -0.5 * (F + F.transpose());
  std::printf("mixed: dsyy %.5g (condensed %.5g), deps_xx %.4g (condensed %.4g), deps_yy %.4g\n", s1(1, 1) - s0(1, 1),
              dsyy_pred, eps(0, 0), der[0], eps(1, 1));
  EXPECT_NEAR(eps(1, 1), de, 1e-3 * de); // the imposed axial strain
  EXPECT_NEAR(s1(1, 1) - s0(1, 1), dsyy_pred, 0.03 * std::abs(dsyy_pred));
  EXPECT_NEAR(eps(0, 0), der[0], 0.05 * de);
  EXPECT_NEAR(std::sqrt(2.0) * eps(0, 1), der[1], 0.05 * de);
}

// Values the engine cannot resolve are refused when the RVE is specified, in
// one line naming the parameter (they hung in the preparation before).
TEST(PeriodicRve, UnresolvableStiffnessAndStressAreRefusedUpFront)
{
  auto refused = [](auto &&change, const std::string &parameter) {
    RveSpec s = small_rve(true);
    change(s);
    try
      {
        PeriodicRve rve(s);
        ADD_FAILURE() << parameter << " accepted";
      }
    catch (const mhbs::InputError &e)
      {
        EXPECT_EQ(std::string(e.what()).rfind(parameter + " = ", 0), 0u) << e.what();
      }
  };
  for (const double kn : {1e-320, 1.0, 1e6, 1e12, 1e20})
    refused([kn](RveSpec &s) { s.base.contact.kn = kn; }, "rve/kn");
  refused([](RveSpec &s) { s.base.contact.ks = 2 * s.base.contact.kn; }, "rve/ks");
  refused([](RveSpec &s) { s.base.sigma_consolidation = 1e30; }, "rve/sigma_consolidation");
  refused([](RveSpec &s) { s.base.sigma_consolidation = 1e-3; }, "rve/sigma_consolidation");
  refused([](RveSpec &s) { s.sigma = 0.1 * s.base.contact.kn; }, "rve/sigma");
  // The edges of the ranges are accepted.
  RveSpec edge         = small_rve(true);
  edge.base.contact.kn = 1e11;
  edge.base.contact.ks = 1e11;
  edge.sigma           = 1e6;
  EXPECT_NO_THROW(PeriodicRve{edge});
}

// A stage that cannot reach its stress within its bound of steps ends the
// preparation with one line naming the stage and the parameters, in seconds.
TEST(PeriodicRve, APreparationStageBeyondItsStepBoundFailsInOneLine)
{
  RveSpec s         = small_rve(true);
  s.max_relax_steps = 400; // far below what settling a generated sample takes
  PeriodicRve rve(s);
  try
    {
      rve.prepare();
      FAIL() << "a 400-step bound was met";
    }
  catch (const mhbs::InputError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("did not reach"), std::string::npos) << what;
      EXPECT_NE(what.find("rve/kn"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
}

// The RVE state file is checksummed: a damaged one is refused, naming it.
TEST(PeriodicRve, ADamagedStateFileIsRefused)
{
  const PeriodicRve &rve  = prepared(true);
  const std::string  path = ::testing::TempDir() + "rve_damaged." + std::to_string(::getpid()) + ".h5";
  rve.write(path);
  {
    std::FILE *f = std::fopen(path.c_str(), "r+b");
    ASSERT_NE(f, nullptr);
    std::fseek(f, 0, SEEK_END);
    const long n = std::ftell(f);
    std::fseek(f, n / 2, SEEK_SET);
    const int c = std::fgetc(f);
    std::fseek(f, n / 2, SEEK_SET);
    std::fputc(c ^ 0x55, f);
    std::fclose(f);
  }
  PeriodicRve copy(small_rve(true));
  try
    {
      copy.read(path);
      FAIL() << "a damaged state file was read";
    }
  catch (const mhbs::InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  std::remove(path.c_str());
}

namespace
{
  /// A 300-disk RVE of the demo's formation (σw = 10 MPa) at σ' = 5 MPa.
  RveSpec formation_rve(Formation formation)
  {
    RveSpec s    = small_rve(true);
    s.formation  = formation;
    s.sigma      = 5e6;
    s.test_state = {10e6, 1.0, 900.0};
    return s;
  }

  double intact_fraction(const PeriodicRve &rve)
  {
    const auto &b = rve.system().bonds;
    return b.i.empty() ? 0.0 : double(b.intact) / double(b.i.size());
  }
} // namespace

TEST(PeriodicRve, InSituFormationKeepsItsBondsWhereTheLaboratorySequenceBreaksThem)
{
  // The criterion: bonds formed at the in-situ stress are intact after
  // preparation (>= 90 %); the paper's laboratory sequence (bonded at 0.2 MPa,
  // consolidated to 5 MPa) breaks most of them, so the same check fails on it.
  PeriodicRve in_situ(formation_rve(Formation::in_situ)), laboratory(formation_rve(Formation::laboratory));
  in_situ.prepare();
  laboratory.prepare();
  ASSERT_FALSE(in_situ.system().bonds.i.empty());
  EXPECT_GE(intact_fraction(in_situ), 0.9);
  EXPECT_LT(intact_fraction(laboratory), 0.9);
  // Both end at the material point's stress, within the consolidation tolerance.
  for (const PeriodicRve *r : {&in_situ, &laboratory})
    {
      EXPECT_NEAR(r->stress()(0, 0) / 5e6, 1.0, r->spec().stress_tolerance);
      EXPECT_NEAR(r->stress()(1, 1) / 5e6, 1.0, r->spec().stress_tolerance);
    }
  EXPECT_TRUE(in_situ.last_increment().converged);
}

TEST(PeriodicRve, InSituFormationAtAnAnisotropicStressReachesTheTensorAndKeepsItsBonds)
{
  // σ' = (6, 4, 0.3) MPa: the host sand carries it (stress ratio 0.2); the
  // tensor servo's tolerance is relative per normal component, and for the
  // shear component relative to the mean (ConsolidateCell's contract).
  RveSpec         s = formation_rve(Formation::in_situ);
  PeriodicRve     rve(s);
  Eigen::Matrix2d target;
  target << 6e6, 0.3e6, 0.3e6, 4e6;
  rve.prepare_in_situ(target);
  const Eigen::Matrix2d sigma = rve.stress();
  // Twice the tolerance: the tight relaxation after the servo moves σ a little.
  EXPECT_NEAR(sigma(0, 0) / target(0, 0), 1.0, 2 * s.stress_tolerance);
  EXPECT_NEAR(sigma(1, 1) / target(1, 1), 1.0, 2 * s.stress_tolerance);
  EXPECT_NEAR(sigma(0, 1), target(0, 1), 2 * s.stress_tolerance * 5e6);
  EXPECT_GE(intact_fraction(rve), 0.9);
}
