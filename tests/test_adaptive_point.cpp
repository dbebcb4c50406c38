// The adaptive material point: the switch criterion (mobilised strength of the
// surrogate's trial state), the switch itself (a DEM RVE consolidated to the
// committed stress), and the state round trip. A 200-disk RVE keeps it fast.
#include "macro/adaptive_point.h"
#include "macro/material_factory.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs;

namespace
{
  macro::MaterialSpec spec(double margin)
  {
    macro::MaterialSpec s;
    s.model                     = "adaptive";
    s.constants.E               = 500e6;
    s.constants.c               = 0.3e6;
    s.constants.phi_deg         = 25;
    s.switch_margin             = margin;
    s.rve.base.sample.particles = 200;
    s.rve.test_state            = {10e6, 1.0, 900.0};
    s.rve.base.S_MH             = 0.4;
    s.rve.base.bond_state.rho   = 900.0;
    s.rve.base.sample.seed      = 3;
    return s;
  }

  macro::Mandel6 insitu() // tension positive: −1 MPa in plane, −0.6 MPa out of plane
  {
    macro::Mandel6 s = macro::Mandel6::Zero();
    s[0] = s[1] = -1e6;
    s[2]        = -0.6e6;
    return s;
  }

  /// A deviatoric strain increment (tension positive): εxx = +e, εyy = −e.
  macro::Mandel6 shear(double e)
  {
    macro::Mandel6 d = macro::Mandel6::Zero();
    d[0] = e, d[1] = -e;
    return d;
  }
} // namespace

TEST(AdaptivePoint, StaysOnTheSurrogateBelowTheMobilisedStrengthThreshold)
{
  const macro::MaterialFactory factory(spec(0.3));
  auto                         p = factory.create(insitu());
  EXPECT_STREQ(p->model_name(), "adaptive");
  EXPECT_STREQ(p->active_model(), "mohr_coulomb");
  // Mobilised strength t/t_f of the surrogate after Δε: t = E/(1+ν)·e for a pure
  // shear (2G e), t_f = c cos φ + s sin φ at s = 1 MPa: 0.272 + 0.423 = 0.694 MPa.
  const double G = 500e6 / (2 * 1.3), tf = 0.3e6 * std::cos(25 * M_PI / 180) + 1e6 * std::sin(25 * M_PI / 180);
  const double e_low = 0.5 * tf / (2 * G), e_high = 0.8 * tf / (2 * G); // t/t_f = 0.5 and 0.8
  const auto   r = p->update(shear(e_low));
  EXPECT_NEAR(0.5 * (r.stress[0] - r.stress[1]), 0.5 * tf, 1e-6 * tf) << "the surrogate's elastic response";
  EXPECT_FALSE(p->refine_if_needed()) << "t/t_f = 0.5 < 1 - 0.3";
  EXPECT_EQ(p->switch_step(), -1);
  EXPECT_EQ(p->cost().contact_updates, 0u) << "no RVE was prepared or run";
  p->update(shear(e_high));
  ASSERT_TRUE(p->refine_if_needed()) << "t/t_f = 0.8 >= 0.7";
  EXPECT_STREQ(p->active_model(), "dem_rve");
  EXPECT_EQ(p->switch_step(), 1) << "no step committed yet: the first";
  // The DEM starts from the committed stress (the in-situ state here), exactly.
  EXPECT_EQ(p->committed_stress(), insitu());
  EXPECT_GT(p->stress_accuracy(), 0.0);
  EXPECT_FALSE(p->refine_if_needed()) << "a DEM point stays DEM";
}

TEST(AdaptivePoint, MarginOneSwitchesAtOnceAndEqualsTheDemModelBitwise)
{
  macro::MaterialSpec          s = spec(1.0);
  const macro::MaterialFactory factory(s);
  auto                         p = factory.create(insitu());
  p->update(macro::Mandel6::Zero());
  ASSERT_TRUE(p->refine_if_needed()) << "margin 1: t/t_f >= 0 always";
  s.model  = "dem_rve";
  auto dem = macro::MaterialFactory(s).create(insitu());
  // σ = σ0: the RVE is not consolidated again, so both points are the same RVE.
  for (const double e : {1e-4, 3e-4})
    {
      const auto a = p->update(shear(e)), b = dem->update(shear(e));
      EXPECT_EQ(a.stress, b.stress);
      EXPECT_EQ(a.tangent, b.tangent);
    }
}

TEST(AdaptivePoint, ASwitchedPointStartsAtAnAnisotropicCommittedStress)
{
  const macro::MaterialFactory factory(spec(0.1));
  auto                         p = factory.create(insitu());
  // Commit a surrogate step at t/t_f = 0.5, then load towards the threshold.
  const double G = 500e6 / (2 * 1.3), tf = 0.3e6 * std::cos(25 * M_PI / 180) + 1e6 * std::sin(25 * M_PI / 180);
  p->update(shear(0.5 * tf / (2 * G)));
  EXPECT_FALSE(p->refine_if_needed());
  p->commit();
  const macro::Mandel6 committed = p->committed_stress();
  EXPECT_GT(committed[0] - committed[1], 0.9 * tf) << "σxx − σyy = 2t (tension positive) = t_f";
  p->update(shear(0.45 * tf / (2 * G))); // t/t_f = 0.95 >= 0.9
  ASSERT_TRUE(p->refine_if_needed());
  EXPECT_EQ(p->switch_step(), 2);
  EXPECT_EQ(p->committed_stress(), committed) << "σ of the point is the committed stress at the switch";
  // The RVE was consolidated to that anisotropic stress: a zero increment returns
  // it within the RVE's stress tolerance (0.2 % of 1 MPa, plus relaxation noise).
  const auto r0 = p->update(macro::Mandel6::Zero());
  for (int i : {0, 1, 5})
    EXPECT_NEAR(r0.stress[i], committed[i], 1e4) << "component " << i;
  EXPECT_GT(p->cost().contact_updates, 0u) << "the consolidation counts";
  // Of the point's three updates, the DEM answered the last one only.
  EXPECT_EQ(p->cost().updates, 3u);
  EXPECT_EQ(p->cost().dem_updates, 1u);
}

TEST(AdaptivePoint, SavedStatesRestoreEitherModelAndRefuseOthers)
{
  const macro::MaterialFactory factory(spec(1.0));
  auto                         p = factory.create(insitu());
  // Before the switch: the surrogate's state.
  const macro::ModelState before = p->save_state();
  EXPECT_EQ(before.model, "adaptive");
  auto q = factory.create(insitu());
  q->restore_state(before);
  EXPECT_STREQ(q->active_model(), "mohr_coulomb");
  // After a switch and a committed DEM step: a restored point continues bitwise.
  p->update(macro::Mandel6::Zero());
  ASSERT_TRUE(p->refine_if_needed());
  p->update(shear(2e-4));
  p->commit();
  const macro::ModelState after = p->save_state();
  auto                    r     = factory.create(insitu());
  r->restore_state(after);
  EXPECT_STREQ(r->active_model(), "dem_rve");
  EXPECT_EQ(r->switch_step(), p->switch_step());
  EXPECT_EQ(r->committed_stress(), p->committed_stress());
  EXPECT_EQ(r->update(shear(1e-4)).stress, p->update(shear(1e-4)).stress);
  // Another model's state is refused with a one-line error naming the model.
  macro::MaterialSpec mc = spec(1.0);
  mc.model               = "mohr_coulomb";
  const auto other       = macro::MaterialFactory(mc).create(insitu())->save_state();
  try
    {
      r->restore_state(other);
      FAIL() << "a mohr_coulomb state was accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("adaptive"), std::string::npos) << e.what();
    }
}

TEST(AdaptivePoint, AMarginOutsideZeroToOneIsRefused)
{
  EXPECT_THROW(macro::MaterialFactory(spec(1.5)).create(insitu()), InputError);
  EXPECT_THROW(macro::MaterialFactory(spec(-0.1)).create(insitu()), InputError);
}

TEST(AdaptivePoint, SwitchesAheadWhenTheLastStepRepeatedReachesTheThreshold)
{
  // Margin 0.3: the switch at t/t_f >= 0.7. A committed step to t/t_f = 0.4:
  // the same step again reaches 0.8 (switch ahead), half of it 0.6 (not).
  const double G = 500e6 / (2 * 1.3), tf = 0.3e6 * std::cos(25 * M_PI / 180) + 1e6 * std::sin(25 * M_PI / 180);
  const double e = 0.4 * tf / (2 * G);
  for (const bool ahead : {true, false})
    {
      macro::MaterialSpec s = spec(0.3);
      s.switch_ahead        = ahead;
      const macro::MaterialFactory factory(s);
      auto                         p = factory.create(insitu());
      EXPECT_FALSE(p->refine_ahead(1.0)) << "no committed step: nothing to predict from";
      p->update(shear(e));
      ASSERT_FALSE(p->refine_if_needed());
      p->commit();
      const macro::Mandel6 committed = p->committed_stress();
      EXPECT_FALSE(p->refine_ahead(0.5)) << "t/t_f = 0.6 predicted";
      EXPECT_FALSE(p->refine_ahead(0.0));
      EXPECT_STREQ(p->active_model(), "mohr_coulomb");
      EXPECT_EQ(p->cost().contact_updates, 0u) << "a prediction runs no RVE";
      // A saved and restored point predicts the same (its last increment is in the state).
      auto q = factory.create(insitu());
      q->restore_state(p->save_state());
      if (!ahead)
        {
          EXPECT_FALSE(p->refine_ahead(1.0)) << "switch_ahead = false";
          EXPECT_FALSE(q->refine_ahead(1.0));
          continue;
        }
      ASSERT_TRUE(p->refine_ahead(1.0)) << "t/t_f = 0.8 predicted >= 0.7";
      ASSERT_TRUE(q->refine_ahead(1.0)) << "the restored point";
      EXPECT_STREQ(p->active_model(), "dem_rve");
      EXPECT_EQ(p->switch_step(), 2) << "the coming step is the first on the RVE";
      EXPECT_EQ(p->committed_stress(), committed) << "the RVE starts from the committed stress";
      EXPECT_FALSE(p->refine_ahead(1.0)) << "a DEM point stays DEM";
      EXPECT_FALSE(p->refine_if_needed());
    }
}
