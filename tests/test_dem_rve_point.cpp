// The DEM RVE behind the MaterialPoint interface: in-situ stress reproduced,
// signs and Mandel conversion against the RVE's own tangent, MFront-like
// commit/rollback semantics. A point built without settings is the one the
// program builds (DemRveSettings{}); tests of another Newton path or tangent
// refresh pass it explicitly.
#include "macro/dem_rve_point.h"
#include "macro/mandel.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs;

namespace
{
  /// `particles` bonded disks at 1 MPa (σw = 10 MPa).
  micro::RveSpec rve_spec(std::size_t particles)
  {
    micro::RveSpec spec;
    spec.base.sample.particles = particles;
    spec.test_state            = {10e6, 1.0, 900.0};
    spec.sigma                 = 1e6;
    return spec;
  }

  const micro::PeriodicRve &prepared()
  {
    // 200 disks: ~1 s to prepare, shared by the tests.
    static const micro::PeriodicRve rve = [] {
      micro::PeriodicRve r(rve_spec(200));
      r.prepare();
      return r;
    }();
    return rve;
  }

  macro::Mandel6 insitu() // tension positive: −1 MPa in plane, −0.6 MPa out of plane
  {
    macro::Mandel6 s = macro::Mandel6::Zero();
    s[0] = s[1] = -1e6;
    s[2]        = -0.6e6;
    return s;
  }

  /// The program's settings with every update restarting from the committed
  /// state (NewtonPath::rollback): σ a function of Δε alone.
  macro::DemRveSettings rollback_path()
  {
    macro::DemRveSettings s;
    s.path = macro::NewtonPath::rollback;
    return s;
  }

  /// The program's settings with the tangent re-probed at every commit.
  macro::DemRveSettings committed_tangent()
  {
    macro::DemRveSettings s;
    s.tangent = macro::TangentRefresh::committed;
    return s;
  }
} // namespace

TEST(DemRvePoint, ReproducesInSituStressAndTheRveTangent)
{
  // Several updates measured against the committed state: the rollback path.
  macro::DemRvePoint p(prepared(), insitu(), rollback_path());
  EXPECT_STREQ(p.model_name(), "dem_rve");
  // Zero increment: only the relaxation noise of the RVE (< 1 % of the stress).
  const auto r0 = p.update(macro::Mandel6::Zero());
  EXPECT_NEAR(r0.stress[0], -1e6, 1e4);
  EXPECT_NEAR(r0.stress[1], -1e6, 1e4);
  // Compression along x (tension-positive ε_xx < 0) raises the compression σxx; the
  // change agrees with C·Δε of the probed tangent within 10 % (same probe size).
  macro::Mandel6 de = macro::Mandel6::Zero();
  de[0]             = -1e-4;
  const auto   r    = p.update(de);
  const double dsxx = r.stress[0] - r0.stress[0], predicted = r.tangent(0, 0) * de[0];
  EXPECT_LT(dsxx, 0.0);
  EXPECT_NEAR(dsxx, predicted, 0.1 * std::abs(predicted));
  EXPECT_GT(r.tangent(0, 0), 0.0);
  EXPECT_NEAR(r.tangent(0, 1), r.tangent(1, 0), 0.05 * r.tangent(0, 0)) << "symmetric";
  EXPECT_GT(p.cost().contact_updates, 0u);
  // Superposition along another path than the probes: Δε = (−1e-4, −0.5e-4, √2·0.3e-4)
  // at once must give C·Δε within 15 % (the probes were one component at a time).
  macro::Mandel6 mix = macro::Mandel6::Zero();
  mix[0] = -1e-4, mix[1] = -0.5e-4, mix[5] = std::sqrt(2.0) * 0.3e-4;
  const auto           rm            = p.update(mix);
  const macro::Mandel6 ds            = rm.stress - r0.stress;
  const macro::Mandel6 predicted_mix = p.probed_tangent() * mix;
  for (int i : {0, 1, 5})
    EXPECT_NEAR(ds[i], predicted_mix[i], 0.15 * predicted_mix.head<2>().cwiseAbs().maxCoeff()) << "component " << i;
  p.rollback();
  EXPECT_EQ(p.committed_stress(), insitu()) << "updates never commit";
}

TEST(DemRvePoint, UpdatesStartFromTheCommittedStateOnTheRollbackPath)
{
  macro::DemRvePoint p(prepared(), insitu(), rollback_path());
  macro::Mandel6     de = macro::Mandel6::Zero();
  de[5]                 = 2e-4; // shear
  const auto a = p.update(de), b = p.update(de);
  EXPECT_EQ(a.stress, b.stress) << "bitwise: the second update rolled back first";
  p.commit();
  EXPECT_EQ(p.committed_stress(), a.stress);
  const auto c = p.update(macro::Mandel6::Zero()); // from the new committed state
  EXPECT_NEAR(c.stress[5], a.stress[5], 0.05 * std::abs(a.stress[5] - insitu()[5]) + 1e3);
  p.rollback();
  EXPECT_EQ(p.committed_stress(), a.stress);
  auto       copy = p.clone();
  const auto d    = copy->update(de);
  const auto e    = p.update(de);
  EXPECT_EQ(d.stress, e.stress) << "a clone continues like the original";
}

TEST(DemRvePoint, ASavedStateContinuesBitwise)
{
  // The FE² checkpoint: a point restored from save_state() into a fresh point
  // (another RVE history) continues exactly like the original. A refreshed
  // tangent, so that the restored one differs from a fresh point's.
  macro::DemRvePoint p(prepared(), insitu(), committed_tangent());
  macro::Mandel6     de = macro::Mandel6::Zero();
  de[1] = -3e-4, de[5] = 1e-4;
  p.update(de);
  p.commit();
  const macro::ModelState s = p.save_state();
  EXPECT_EQ(s.model, "dem_rve");
  macro::DemRvePoint q(prepared(), insitu(), committed_tangent());
  EXPECT_NE(q.probed_tangent(), p.probed_tangent());
  q.restore_state(s);
  EXPECT_EQ(q.committed_stress(), p.committed_stress());
  EXPECT_EQ(q.probed_tangent(), p.probed_tangent());
  EXPECT_EQ(q.cost().contact_updates, p.cost().contact_updates);
  const auto a = p.update(de), b = q.update(de);
  EXPECT_EQ(a.stress, b.stress);
  EXPECT_EQ(q.rve().system().bonds.breaks.size(), p.rve().system().bonds.breaks.size());
  macro::ModelState wrong = s;
  wrong.model             = "mohr_coulomb";
  EXPECT_THROW(q.restore_state(wrong), InputError);
  wrong = s;
  wrong.integers.pop_back();
  EXPECT_THROW(q.restore_state(wrong), InputError) << "a truncated record";
}

TEST(DemRvePoint, ContinueTrialAppliesOnlyTheCorrectionLikeAStandaloneRve)
{
  // Newton path continue_trial: updates Δε1, Δε2 of one load step apply Δε1,
  // then Δε2 − Δε1, to the trial RVE, so the point's stress change equals that
  // of the standalone RVE driven by the same two increments, bit for bit.
  macro::DemRveSettings continuing;
  continuing.path = macro::NewtonPath::continue_trial;
  macro::DemRvePoint p(prepared(), insitu(), continuing);
  micro::PeriodicRve rve(prepared());
  const auto         ref = rve.stress();
  macro::Mandel6     d1 = macro::Mandel6::Zero(), d2 = macro::Mandel6::Zero();
  d1[0] = -2e-4, d2[0] = -3e-4, d2[5] = 0.5e-4;
  p.update(d1);
  const auto r = p.update(d2);
  rve.apply_strain_increment(macro::to_compression_2d(d1));
  const auto s = rve.apply_strain_increment(macro::to_compression_2d(d2 - d1));
  EXPECT_EQ(r.stress[0], insitu()[0] - (s(0, 0) - ref(0, 0)));
  EXPECT_EQ(r.stress[1], insitu()[1] - (s(1, 1) - ref(1, 1)));
  // Rolled back, the next update starts from the committed RVE again.
  p.rollback();
  EXPECT_EQ(p.update(d2).stress, macro::DemRvePoint(prepared(), insitu(), rollback_path()).update(d2).stress);
}

TEST(DemRvePoint, AWildIncrementFailsWithAStepRatioInsteadOfRunningForever)
{
  // A Newton iterate of 5 % strain would cost ~5e5 DEM steps: the point fails
  // at once (max_increment 1 %) and suggests the step ratio that fits.
  macro::DemRvePoint p(prepared(), insitu());
  macro::Mandel6     de = macro::Mandel6::Zero();
  de[0]                 = -0.05;
  const auto r          = p.update(de);
  EXPECT_EQ(r.status, macro::UpdateStatus::failed);
  EXPECT_NEAR(r.step_ratio, 0.1, 1e-12);
  EXPECT_EQ(r.stress, insitu());
  EXPECT_EQ(p.cost().contact_updates, 0u) << "no DEM step was taken";
}

TEST(DemRvePoint, TangentIsRefreshedAtCommitOnlyWhenAsked)
{
  // A committed compression of 0.05 % changes the RVE's stiffness (contacts
  // close); the tangent in use follows it only with TangentRefresh::committed,
  // and only while the probed one is positive definite.
  macro::DemRvePoint refreshed(prepared(), insitu(), committed_tangent());
  macro::DemRvePoint frozen(prepared(), insitu()); // the program's default: TangentRefresh::initial
  EXPECT_EQ(refreshed.probed_tangent(), frozen.probed_tangent()) << "same RVE, same probes";
  macro::Mandel6 de = macro::Mandel6::Zero();
  de[1]             = -5e-4;
  for (auto *p : {&refreshed, &frozen})
    {
      p->update(de, macro::TangentRequest::none);
      p->commit();
    }
  const macro::Tangent6 initial = frozen.probed_tangent();
  EXPECT_GT((refreshed.probed_tangent() - initial).norm(), 1e-3 * initial.norm());
  const Eigen::Matrix3d c = refreshed.probed_tangent()({0, 1, 5}, {0, 1, 5});
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (c + c.transpose())).eigenvalues().minCoeff(), 0.0);
  EXPECT_EQ(refreshed.update(de).tangent, refreshed.probed_tangent());
  EXPECT_EQ(frozen.update(de).tangent, initial);
  EXPECT_EQ(frozen.update(de, macro::TangentRequest::none).tangent, macro::Tangent6::Zero());
}

TEST(DemRvePoint, AnUnrelaxedRveSaysInaccurate)
{
  // Relaxation capped far below what the tolerance needs: the stress comes back,
  // flagged inaccurate, so that the FE code can count or refine it.
  const micro::RveSpec spec = rve_spec(100);
  micro::PeriodicRve   rve(spec);
  rve.prepare();
  micro::RveSpec tight          = spec;
  tight.ufr_tolerance           = 1e-12;
  tight.stress_change_tolerance = 1e-12;
  tight.max_relax_steps         = 10;
  micro::PeriodicRve capped(tight);
  capped.restore(rve.save());
  macro::DemRvePoint p(capped, insitu());
  macro::Mandel6     de = macro::Mandel6::Zero();
  de[0]                 = -1e-4;
  EXPECT_EQ(p.update(de).status, macro::UpdateStatus::inaccurate);
  macro::DemRvePoint relaxed(rve, insitu());
  EXPECT_EQ(relaxed.update(de).status, macro::UpdateStatus::ok);
}

TEST(DemRvePoint, AnRveWhoseBondsHaveAllBrokenGoesOnAsSand)
{
  // Pure shear at constant volume far past the peak (8 %): the bonds break, the
  // point goes on as a frictional packing: every update returns a finite,
  // compressive stress and the probed tangent stays positive definite.
  macro::DemRveSettings refreshed_rollback = rollback_path();
  refreshed_rollback.tangent               = macro::TangentRefresh::committed;
  macro::DemRvePoint p(prepared(), insitu(), refreshed_rollback);
  macro::Mandel6     de = macro::Mandel6::Zero();
  de[0] = 5e-3, de[1] = -5e-3;
  for (int k = 0; k < 16; ++k)
    {
      const auto r = p.update(de);
      ASSERT_NE(r.status, macro::UpdateStatus::failed) << "increment " << k;
      ASSERT_TRUE(r.stress.allFinite());
      ASSERT_LT(r.stress[0] + r.stress[1], 0.0) << "compressive mean stress, increment " << k;
      p.commit();
    }
  EXPECT_LT(p.diagnostics().intact_bond_fraction, 0.02) << "the bonds have (nearly) all broken";
  const Eigen::SelfAdjointEigenSolver<macro::Tangent6> eig(0.5 * (p.probed_tangent() + p.probed_tangent().transpose()));
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  const auto r = p.update(macro::Mandel6::Zero());
  EXPECT_NE(r.status, macro::UpdateStatus::failed);
  EXPECT_NEAR(r.stress[0], p.committed_stress()[0], 0.05 * std::abs(p.committed_stress()[0]));
}

TEST(SecantTangent, SatisfiesTheSecantConditionAndStaysPositiveDefinite)
{
  // A hand-made SPD C0 (in plane, Pa) and a step s: with y = 0.3 C0 s (a point
  // softened to 30 %), C s = y to round-off (1e-12 relative), C is symmetric and
  // positive definite, and a direction C0-conjugate to s keeps C0's response.
  Eigen::Matrix3d C0;
  C0 << 3e9, 1e9, 0.1e9, 1e9, 2.5e9, -0.2e9, 0.1e9, -0.2e9, 1.2e9;
  const Eigen::Vector3d s(-1e-4, 2e-5, 3e-5), y = 0.3 * C0 * s;
  const Eigen::Matrix3d C = macro::secant_tangent(C0, s, y);
  EXPECT_LE((C * s - y).norm(), 1e-12 * y.norm());
  EXPECT_LE((C - C.transpose()).norm(), 1e-12 * C.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues().minCoeff(), 0.0);
  // t ⟂ C0 s: C t = C0 t − C0 s (sᵀC0 t)/sᵀC0s + ... = C0 t − 0 + y (yᵀt)/yᵀs, yᵀt = 0.3 sᵀC0 t = 0.
  const Eigen::Vector3d C0s = C0 * s, u(1, 0, 0);
  const Eigen::Vector3d t   = u - C0s * (C0s.dot(u) / C0s.squaredNorm()); // ⟂ C0 s
  EXPECT_LE((C * t - C0 * t).norm(), 1e-9 * (C0 * t).norm());
}

TEST(SecantTangent, PastThePeakTheCurvatureIsHeldAtTheFloor)
{
  // y = −0.5 C0 s (softening): Powell's damping gives sᵀC s = 0.05 sᵀC0 s exactly
  // (the floor), and C stays positive definite; s = 0 returns C0 unchanged.
  Eigen::Matrix3d C0;
  C0 << 3e9, 1e9, 0, 1e9, 2.5e9, 0, 0, 0, 1.2e9;
  const Eigen::Vector3d s(-1e-4, 2e-5, 3e-5), y = -0.5 * C0 * s;
  const Eigen::Matrix3d C = macro::secant_tangent(C0, s, y, 0.05);
  EXPECT_NEAR(s.dot(C * s), 0.05 * s.dot(C0 * s), 1e-12 * s.dot(C0 * s));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (C + C.transpose())).eigenvalues().minCoeff(), 0.0);
  EXPECT_EQ(macro::secant_tangent(C0, Eigen::Vector3d::Zero(), y), C0);
}

TEST(DemRvePoint, SecantTangentFollowsTheCommittedStep)
{
  // rve/tangent = secant: after a committed step Δε with stress change Δσ, the
  // tangent in use maps Δε to Δσ (in plane, to round-off relative to |Δσ|).
  macro::DemRveSettings secant;
  secant.tangent = macro::TangentRefresh::secant;
  macro::DemRvePoint p(prepared(), insitu(), secant);
  macro::Mandel6     de       = macro::Mandel6::Zero();
  de[1]                       = -5e-4;
  const macro::Mandel6 before = p.committed_stress();
  p.update(de, macro::TangentRequest::none);
  p.commit();
  const macro::Mandel6  dsigma = p.committed_stress() - before;
  const Eigen::Vector3d s(de[0], de[1], de[5]), y(dsigma[0], dsigma[1], dsigma[5]);
  const Eigen::Matrix3d c = p.probed_tangent()({0, 1, 5}, {0, 1, 5});
  EXPECT_LE((c * s - y).norm(), 1e-9 * y.norm());
}
