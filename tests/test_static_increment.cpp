// The static RVE increment (micro/static_increment.h, rve/increment_solver =
// static): on an elastic path it equals a slow, tight explicit reference; a
// bond break hands the increment over to the explicit DEM, whose answer it
// then is bit for bit; a run saved and restored between static increments
// continues bitwise. 300-disk RVEs (σw = 10 MPa, σ' = 1 MPa): seconds per test.
#include "micro/flat_state.h"
#include "micro/rve.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <vector>

using namespace mhbs::micro;

namespace
{
  RveSpec spec_10MPa(Formation formation)
  {
    RveSpec s;
    s.base.sample.particles = 300;
    s.base.sample.seed      = 3;
    s.sigma                 = 1e6;
    s.test_state            = {10e6, 1.0, 900.0};
    s.formation             = formation;
    return s;
  }

  const PeriodicRve &prepared(Formation formation)
  {
    static PeriodicRve *rve[2] = {nullptr, nullptr};
    const int           k      = formation == Formation::in_situ;
    if (!rve[k])
      {
        rve[k] = new PeriodicRve(spec_10MPa(formation));
        rve[k]->prepare();
      }
    return *rve[k];
  }

  RveSpec with_solver(const PeriodicRve &rve, IncrementSolver solver)
  {
    RveSpec s          = rve.spec();
    s.increment_solver = solver;
    return s;
  }

  /// The explicit reference of bench/rve_accuracy: slow loading, tight relaxation.
  RveSpec reference(const PeriodicRve &rve)
  {
    RveSpec r         = with_solver(rve, IncrementSolver::explicit_dem);
    r.relax_rule      = RelaxRule::unbalanced_force;
    r.ufr_tolerance   = 1e-7;
    r.strain_rate     = 0.01;
    r.max_relax_steps = 2000000;
    return r;
  }

  struct Path
  {
    std::vector<Matrix2> sigma;
    std::size_t          breaks = 0, answered = 0;
  };

  Path run(const PeriodicRve &prepared, const RveSpec &spec, const std::vector<Matrix2> &increments)
  {
    PeriodicRve rve(spec, prepared);
    Path        p{{rve.stress()}};
    for (const Matrix2 &e : increments)
      {
        p.sigma.push_back(rve.apply_strain_increment(e));
        p.breaks += rve.last_increment().breaks;
        p.answered += rve.last_increment().solved_static;
      }
    return p;
  }

  /// max_k ‖Δσ_k − Δσ_k,ref‖ / ‖Δσ_n,ref‖ (bench/rve_accuracy's e_dsig).
  double path_error(const Path &p, const Path &ref)
  {
    const auto &s = p.sigma, &r = ref.sigma;
    double      e = 0;
    for (std::size_t k = 1; k < s.size(); ++k)
      e = std::max(e, ((s[k] - s[0]) - (r[k] - r[0])).norm() / (r.back() - r[0]).norm());
    return e;
  }

  bool bitwise(const Matrix2 &a, const Matrix2 &b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 4) == 0; }

  bool same(const std::vector<double> &u, const std::vector<double> &v)
  {
    return u.size() == v.size() && std::memcmp(u.data(), v.data(), u.size() * sizeof(double)) == 0;
  }

  Matrix2 axial(double e)
  {
    Matrix2 m = Matrix2::Zero();
    m(1, 1)   = e;
    return m;
  }

  Matrix2 general()
  {
    Matrix2 e;
    e << 0.4e-4, 0.3e-4, 0.3e-4, 1.0e-4;
    return e;
  }
} // namespace

// An elastic path (three axial increments of 1e-4 and one with shear, no bond
// breaks) on both formations: every increment answered by Newton, within 0.01 %
// of the stress change of the slow, tight explicit reference (the accuracy
// target of issue 35; measured: about 1e-6 relative). The explicit defaults on
// the same path are printed beside it.
TEST(StaticIncrement, EqualsTheExplicitReferenceOnAnElasticPath)
{
  const std::vector<Matrix2> path{axial(1e-4), axial(1e-4), axial(1e-4), general()};
  for (Formation f : {Formation::in_situ, Formation::laboratory})
    {
      const PeriodicRve &rve = prepared(f);
      const Path         ref = run(rve, reference(rve), path);
      ASSERT_EQ(ref.breaks, 0u) << "an elastic path: the reference is well defined";
      const Path   st       = run(rve, with_solver(rve, IncrementSolver::static_equilibrium), path);
      const Path   ex       = run(rve, with_solver(rve, IncrementSolver::explicit_dem), path);
      const double e_static = path_error(st, ref), e_explicit = path_error(ex, ref);
      std::printf("%s: static %.3g %%, explicit defaults %.3g %% of the stress change\n",
                  f == Formation::in_situ ? "in situ" : "laboratory", 100 * e_static, 100 * e_explicit);
      EXPECT_EQ(st.answered, path.size());
      EXPECT_EQ(st.breaks, 0u);
      EXPECT_LT(e_static, 1e-4);
    }
}

// A path that breaks bonds: axial increments until the explicit DEM breaks one.
// Every increment before it is static; the increment whose equilibrium would
// break a bond is handed over (fallback bond_break) and its answer is the
// explicit DEM's from the same start state, bit for bit, with the same breaks.
TEST(StaticIncrement, HandsOverToTheExplicitDemOnABondBreak)
{
  const PeriodicRve &prepared_rve = prepared(Formation::laboratory);
  PeriodicRve        rve(with_solver(prepared_rve, IncrementSolver::static_equilibrium), prepared_rve);
  const RveSpec      explicit_spec = with_solver(prepared_rve, IncrementSolver::explicit_dem);
  bool               handed_over   = false;
  for (int k = 0; k < 40 && !handed_over; ++k)
    {
      PeriodicRve   expl(explicit_spec, rve); // the same start state, explicit
      const Matrix2 s = rve.apply_strain_increment(axial(2e-4));
      const auto   &c = rve.last_increment();
      if (c.solved_static)
        {
          EXPECT_EQ(c.breaks, 0u);
          continue;
        }
      handed_over = true;
      EXPECT_EQ(c.fallback, StaticFallback::bond_break) << "increment " << k;
      const Matrix2 s_expl = expl.apply_strain_increment(axial(2e-4));
      EXPECT_TRUE(bitwise(s, s_expl)) << "increment " << k;
      EXPECT_GT(c.breaks, 0u);
      EXPECT_EQ(c.breaks, expl.last_increment().breaks);
      std::printf("handed over at increment %d: %zu breaks\n", k, c.breaks);
    }
  EXPECT_TRUE(handed_over);
}

// Checkpoint and restart in the middle of a static run: the state committed
// and saved after two static increments (FlatState, as a wellbore checkpoint
// holds it) and loaded into a fresh RVE continues bitwise — stress and state
// after two more, although the first run's later increments reuse its
// factorised tangent (the cache is emptied at commit, StaticTangent).
TEST(StaticIncrement, ARestartBetweenStaticIncrementsContinuesBitwise)
{
  const PeriodicRve &prepared_rve = prepared(Formation::in_situ);
  const RveSpec      spec         = with_solver(prepared_rve, IncrementSolver::static_equilibrium);
  PeriodicRve        a(spec, prepared_rve);
  a.apply_strain_increment(axial(1e-4));
  a.apply_strain_increment(general());
  a.commit();
  FlatState f;
  a.save(f);
  PeriodicRve b(spec, prepared_rve);
  b.load(f);
  for (const Matrix2 &e : {axial(1e-4), general()})
    {
      const Matrix2 sa = a.apply_strain_increment(e), sb = b.apply_strain_increment(e);
      EXPECT_TRUE(a.last_increment().solved_static);
      EXPECT_TRUE(bitwise(sa, sb));
    }
  const auto &pa = a.system().particles, &pb = b.system().particles;
  EXPECT_TRUE(same(pa.x, pb.x) && same(pa.y, pb.y) && same(pa.theta, pb.theta));
  EXPECT_TRUE(same(a.system().pairs.fs, b.system().pairs.fs));
}

// The shear histories a static increment leaves are the explicit engine's: an
// explicit increment after a static one gives, within the explicit defaults'
// own error, what it gives after the explicit reference's increment.
TEST(StaticIncrement, ExplicitIncrementsContinueFromAStaticOne)
{
  const PeriodicRve &rve = prepared(Formation::laboratory);
  PeriodicRve        st(with_solver(rve, IncrementSolver::static_equilibrium), rve), ref(reference(rve), rve);
  st.apply_strain_increment(general());
  ref.apply_strain_increment(general());
  ASSERT_TRUE(st.last_increment().solved_static);
  PeriodicRve  after_static(reference(rve), st);
  const auto   s0 = ref.stress(), s1 = ref.apply_strain_increment(axial(1e-4));
  const auto   t0 = after_static.stress(), t1 = after_static.apply_strain_increment(axial(1e-4));
  const double e = ((t1 - t0) - (s1 - s0)).norm() / (s1 - s0).norm();
  std::printf("explicit increment after a static one: %.3g %% of its stress change\n", 100 * e);
  EXPECT_LT(e, 1e-4);
}

// The Verlet list holds every pair that may touch only while the disks move
// less than its skin: a static equilibrium beyond it is refused (beyond_skin)
// and nothing is applied; with the list's own skin the same increment is
// answered. (The skin is made tiny by hand, as a proxy for a large increment.)
TEST(StaticIncrement, AnEquilibriumBeyondTheVerletSkinIsHandedOver)
{
  PeriodicRve         rve = prepared(Formation::in_situ);
  const Matrix2       F   = affine_map(general());
  dem::PeriodicSystem a = rve.system(), b = rve.system();
  StaticTangent       ta, tb;
  StaticIncrement     normal(a, F, ta);
  EXPECT_EQ(normal.solve().fallback, StaticFallback::none);
  b.skin = 1e-12;
  StaticIncrement tiny(b, F, tb);
  EXPECT_EQ(tiny.solve().fallback, StaticFallback::beyond_skin);
}
