// The material-point contract (macro/material_point.h) as the FE code relies on
// it: tangent on request, status, the model's own yield margin and cost, tagged
// states that restore exactly, a registry and a factory that shares prototypes,
// and updates of independent points that give the same bits in any order.
#include "macro/linear_elastic.h"
#include "macro/material_factory.h"
#include "macro/mohr_coulomb.h"
#include "macro/state_archive.h"
#include "macro/update_pass.h"
#include "micro/input_error.h"
#include "micro/numerical_failure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <thread>

using namespace mhbs;
using namespace mhbs::macro;

namespace
{
  MaterialSpec mohr_coulomb_spec()
  {
    MaterialSpec m;
    m.model                = "mohr_coulomb";
    MohrCoulombMaterial &k = m.constants;
    k.E = 100e6, k.nu = 0.3, k.c = 0.6e6, k.phi_deg = 20, k.psi_deg = 5;
    return m;
  }

  Mandel6 in_situ() // tension positive: 5 MPa in plane, ν(σx + σy) out of plane
  {
    Mandel6 s = Mandel6::Zero();
    s[0] = s[1] = -5e6;
    s[2]        = -3e6;
    return s;
  }

  /// Deterministic pseudo-random strain increments (SplitMix64): no
  /// implementation-defined distributions.
  Mandel6 random_increment(std::uint64_t i, double size)
  {
    Mandel6 e;
    for (int k = 0; k < 6; ++k)
      {
        std::uint64_t z = (i * 6 + k + 1) * 0x9E3779B97F4A7C15ull;
        z               = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z               = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        e[k] = size * (double(z >> 11) / double(1ull << 53) - 0.5);
      }
    return e;
  }

  Mandel6 plastic_increment() // a deviatoric strain that takes the in-situ state far past yield
  {
    Mandel6 e = Mandel6::Zero();
    e[0] = 0.05, e[1] = -0.05;
    return e;
  }
} // namespace

TEST(MaterialContract, TangentOnlyWhenAskedSameStressEitherWay)
{
  auto       p    = make_material_point(mohr_coulomb_spec(), in_situ());
  const auto none = p->update(plastic_increment(), TangentRequest::none);
  const auto el   = p->update(plastic_increment(), TangentRequest::elastic);
  const auto cons = p->update(plastic_increment(), TangentRequest::consistent);
  EXPECT_TRUE(p->yielding());
  EXPECT_EQ(none.stress, cons.stress) << "the request changes the tangent, never the stress";
  EXPECT_EQ(el.stress, cons.stress);
  EXPECT_EQ(none.tangent, Tangent6::Zero());
  EXPECT_EQ(el.tangent, isotropic_elastic_tangent(100e6, 0.3));
  EXPECT_GT((cons.tangent - el.tangent).norm(), 0.1 * el.tangent.norm()) << "plastic: consistent ≠ elastic";
  EXPECT_EQ(cons.status, UpdateStatus::ok);
  EXPECT_EQ(p->cost().updates, 3u);
  EXPECT_EQ(p->cost().contact_updates, 0u);
}

TEST(MaterialContract, YieldMarginIsTheModelsOwn)
{
  // In situ (isotropic 5 MPa) lies inside: the margin is −(2c cosφ + 2σm sinφ) /
  // (2c cosφ + 2σm sinφ) = −1 exactly, since τ = 0. After a committed in-plane
  // plastic return the state is on the surface. Linear elasticity has no strength.
  auto p = make_material_point(mohr_coulomb_spec(), in_situ());
  EXPECT_DOUBLE_EQ(p->yield_margin(), -1.0);
  p->update(plastic_increment());
  p->commit();
  EXPECT_NEAR(p->yield_margin(), 0.0, 1e-9);
  MaterialSpec el = mohr_coulomb_spec();
  el.model        = "elastic";
  EXPECT_EQ(make_material_point(el, in_situ())->yield_margin(), -std::numeric_limits<double>::infinity());
}

TEST(MaterialContract, TaggedStatesRestoreExactlyAndRefuseOtherModels)
{
  auto p = make_material_point(mohr_coulomb_spec(), in_situ());
  p->update(plastic_increment());
  p->commit();
  const ModelState st = p->save_state();
  EXPECT_EQ(st.model, "mohr_coulomb");
  auto q = make_material_point(mohr_coulomb_spec(), in_situ());
  q->restore_state(st);
  EXPECT_EQ(q->committed_stress(), p->committed_stress());
  EXPECT_TRUE(q->yielding()) << "the committed step's yielding comes back";
  const Mandel6 more = 0.3 * plastic_increment();
  EXPECT_EQ(q->update(more).stress, p->update(more).stress) << "a restored point continues bitwise";

  MaterialSpec el = mohr_coulomb_spec();
  el.model        = "elastic";
  auto e          = make_material_point(el, in_situ());
  EXPECT_THROW(e->restore_state(st), InputError) << "another model's state";
  ModelState short_state = st;
  short_state.reals.pop_back();
  EXPECT_THROW(q->restore_state(short_state), InputError) << "a truncated state";
  ModelState bad_type = st;
  bad_type.reals[13]  = 7;
  EXPECT_THROW(q->restore_state(bad_type), InputError) << "an impossible return type";
}

TEST(MaterialContract, ArchiveHoldsMixedModelsAndDetectsDamage)
{
  MaterialSpec el = mohr_coulomb_spec();
  el.model        = "elastic";
  auto         a = make_material_point(el, in_situ()), b = make_material_point(mohr_coulomb_spec(), in_situ());
  StateArchive arch;
  ModelState   with_ints{"elastic", a->save_state().reals, {3, -4, 1ll << 40}};
  arch.add(a->save_state());
  arch.add(b->save_state());
  arch.add(with_ints);
  EXPECT_EQ(arch.models.size(), 2u);
  StateArchive copy;
  copy.set_models_text(arch.models_text());
  copy.index = arch.index, copy.reals = arch.reals, copy.integers = arch.integers;
  StateArchive::Reader r(copy);
  EXPECT_EQ(r.next().reals, a->save_state().reals);
  EXPECT_EQ(r.next().model, "mohr_coulomb");
  EXPECT_EQ(r.next().integers, with_ints.integers);
  EXPECT_TRUE(r.at_end());
  EXPECT_THROW(r.next(), InputError) << "more points than states";
  copy.reals.resize(3);
  StateArchive::Reader damaged(copy);
  EXPECT_THROW(damaged.next(), InputError);
}

TEST(MaterialContract, RegistryAndFactoryShareOnePrototype)
{
  EXPECT_EQ(material_model_names(), "elastic|mohr_coulomb|dem_rve|adaptive");
  EXPECT_EQ(model_id("mohr_coulomb"), 1);
  EXPECT_EQ(model_id("dem_rve"), 2);
  EXPECT_EQ(model_id("unknown"), -1);
  try
    {
      material_model("dem");
      FAIL() << "an unknown model must be refused";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("allowed: elastic|mohr_coulomb|dem_rve"), std::string::npos) << e.what();
    }
  const MaterialFactory f(mohr_coulomb_spec());
  for (int i = 0; i < 100; ++i)
    EXPECT_STREQ(f.create(in_situ(), 0.01 * (1 + i))->model_name(), "mohr_coulomb");
  EXPECT_EQ(f.prototypes(), 1u) << "without softening regularisation the cell size does not matter";
  EXPECT_STREQ(f.create("elastic", in_situ())->model_name(), "elastic") << "a model switch";
  EXPECT_EQ(f.prototypes(), 2u);
  MaterialSpec soft                = mohr_coulomb_spec();
  soft.constants.softening_modulus = -1e6;
  soft.softening_length            = 0.01;
  const MaterialFactory g(soft);
  g.create(in_situ(), 0.01), g.create(in_situ(), 0.02), g.create(in_situ(), 0.01);
  EXPECT_EQ(g.prototypes(), 2u) << "one prototype per cell size with regularised softening";
}

TEST(MaterialContract, ConcurrentUpdatesOfClonesEqualTheSerialLoop)
{
  // The wellbore's material pass updates the points of a rank in parallel: each
  // point is independent, so threads must reproduce the serial loop bit for bit.
  const MaterialFactory                       f(mohr_coulomb_spec());
  const int                                   n = 4000;
  std::vector<std::unique_ptr<MaterialPoint>> serial, parallel;
  for (int i = 0; i < n; ++i)
    serial.push_back(f.create(in_situ())), parallel.push_back(f.create(in_situ()));
  std::vector<MaterialResponse> a(n), b(n);
  for (int i = 0; i < n; ++i)
    a[i] = serial[i]->update(random_increment(i, 0.03));
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&, t] {
      for (int i = t; i < n; i += 4) // interleaved: neighbours on different threads
        b[i] = parallel[i]->update(random_increment(i, 0.03));
    });
  for (auto &th : pool)
    th.join();
  int yielding = 0;
  for (int i = 0; i < n; ++i)
    {
      ASSERT_EQ(a[i].stress, b[i].stress) << i;
      ASSERT_EQ(a[i].tangent, b[i].tangent) << i;
      yielding += serial[i]->yielding();
    }
  EXPECT_GT(yielding, n / 10) << "the increments exercise the plastic returns too";
  EXPECT_LT(yielding, n) << "and elastic steps";
}

namespace
{
  /// A test-only model whose compute runs `body` (which may throw).
  class ThrowingPoint final : public MaterialPoint
  {
  public:
    explicit ThrowingPoint(std::function<void()> body)
      : body_(std::move(body))
    {}
    void                           commit() override {}
    void                           rollback() override {}
    Mandel6                        committed_stress() const override { return Mandel6::Zero(); }
    Tangent6                       elastic_tangent() const override { return Tangent6::Identity(); }
    const char                    *model_name() const override { return "throwing"; }
    std::unique_ptr<MaterialPoint> clone() const override { return std::make_unique<ThrowingPoint>(body_); }
    ModelState                     save_state() const override { return {"throwing", {}, {}}; }
    void                           restore_state(const ModelState &) override {}

  protected:
    MaterialResponse compute(const Mandel6 &, TangentRequest) override
    {
      body_();
      MaterialResponse r;
      r.tangent = Tangent6::Identity();
      return r;
    }

  private:
    std::function<void()> body_;
  };
} // namespace

// A numerical failure inside a model's compute is that point's failed status:
// the load step is cut back.
TEST(MaterialUpdatePass, ANumericalFailureIsAFailedStatus)
{
  ThrowingPoint    p([] { throw NumericalFailure("increment too large"); });
  MaterialResponse r = update_or_fail(p, Mandel6::Zero(), TangentRequest::consistent);
  EXPECT_EQ(r.status, UpdateStatus::failed);
  EXPECT_EQ(p.cost().updates, 1u);
}

// A bug inside a model's compute (here a std::logic_error) is not a cutback:
// it leaves the update with its type and message.
TEST(MaterialUpdatePass, ABugIsNotACutback)
{
  ThrowingPoint p([] { throw std::logic_error("a bug in the model"); });
  try
    {
      update_or_fail(p, Mandel6::Zero(), TangentRequest::consistent);
      FAIL() << "the logic_error was swallowed";
    }
  catch (const std::logic_error &e)
    {
      EXPECT_STREQ(e.what(), "a bug in the model");
    }
}

// Over many points on several threads: the numerical failures are failed
// statuses, the first other exception in point order is returned with its type
// (the same for any thread count), and a pass without one returns null.
TEST(MaterialUpdatePass, TheFirstBugInPointOrderKeepsItsType)
{
  std::vector<std::unique_ptr<MaterialPoint>> points;
  for (int i = 0; i < 64; ++i)
    points.push_back(std::make_unique<ThrowingPoint>([i] {
      if (i % 5 == 0)
        throw NumericalFailure("too large");
      if (i == 37)
        throw std::out_of_range("point 37");
      if (i == 50)
        throw std::logic_error("point 50");
    }));
  for (unsigned threads : {1u, 4u})
    {
      std::vector<MaterialResponse> r(points.size());
      const auto                    pass = [&](long end) {
        return first_exception(end, threads, 16, [&](long i) {
          r[i] = update_or_fail(*points[i], Mandel6::Zero(), TangentRequest::consistent);
        });
      };
      EXPECT_FALSE(pass(37)) << threads << " threads";
      for (int i = 0; i < 37; ++i)
        EXPECT_EQ(r[i].status, i % 5 == 0 ? UpdateStatus::failed : UpdateStatus::ok) << i;
      const std::exception_ptr error = pass(64);
      ASSERT_TRUE(error);
      EXPECT_THROW(std::rethrow_exception(error), std::out_of_range) << threads << " threads";
    }
}

TEST(MaterialUpdatePass, ANumericalFailureMessageIsOneLine)
{
  EXPECT_STREQ(NumericalFailure("a\nb\x1b").what(), "a\\x0ab\\x1b");
}
