// Eq 6 and its inverse against hand-computed values.
#include "micro/bond_geometry.h"
#include "micro/input_error.h"
#include "micro/saturation.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs::micro;

namespace
{
  std::vector<BondedPair> sample_pairs()
  {
    std::vector<BondedPair> pairs;
    for (int i = 0; i < 200; ++i)
      pairs.push_back({3.0e-3 + 1.5e-3 * (i % 10) / 9.0, (i % 3) * 0.1e-3});
    return pairs;
  }
  // 200 bonds in 0.2 m × 0.2 m: S_MH(β = 2) ≈ 0.52, so 0.9 is out of reach.
  const SaturationSample sample{0.04, 0.25, 0.20};
} // namespace

TEST(Saturation, SinglePairByHand)
{
  const double R = 3.8e-3, beta = 0.5, A = 1e-4;
  const double Ab       = R * R * (1.0 - 0.5 * std::sqrt(0.9375) - 2 * std::asin(0.25));
  const double expected = (1.25 / (0.25 * A)) * Ab + 0.2;
  EXPECT_NEAR(saturation({{R, 0.0}}, beta, {A, 0.25, 0.2}), expected, 1e-14);
}

TEST(Saturation, IncreasesStrictlyWithBeta)
{
  const auto pairs = sample_pairs();
  double     prev  = saturation(pairs, 0.0, sample);
  EXPECT_DOUBLE_EQ(prev, 0.2);
  for (double b = 0.1; b < 2.0; b += 0.1)
    {
      const double s = saturation(pairs, b, sample);
      EXPECT_GT(s, prev);
      prev = s;
    }
}

TEST(Saturation, InverseRoundTrip)
{
  const auto pairs = sample_pairs();
  for (double target : {0.25, 0.3, 0.4, 0.45})
    {
      const double beta = beta_for_saturation(pairs, target, sample);
      EXPECT_GT(beta, 0.0);
      EXPECT_LT(beta, 2.0);
      EXPECT_NEAR(saturation(pairs, beta, sample), target, 1e-11);
    }
}

TEST(Saturation, UnreachableTargetIsAnInputError)
{
  const auto pairs = sample_pairs();
  EXPECT_THROW(beta_for_saturation(pairs, 0.15, sample), mhbs::InputError); // ≤ S_MH0
  EXPECT_THROW(beta_for_saturation(pairs, 0.9, sample), mhbs::InputError);  // beyond β = 2
  EXPECT_THROW(beta_for_saturation({}, 0.3, sample), mhbs::InputError);     // no bonds
  try
    {
      beta_for_saturation(pairs, 0.9, sample);
    }
  catch (const mhbs::InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("S_MH"), std::string::npos);
    }
}

TEST(Saturation, GapsRaiseSaturationAtFixedBeta)
{
  std::vector<BondedPair> touching{{3.8e-3, 0.0}}, gapped{{3.8e-3, 0.2e-3}};
  const double            d = saturation(gapped, 0.5, sample) - saturation(touching, 0.5, sample);
  EXPECT_NEAR(d, (1.25 / (0.25 * sample.area)) * 0.2e-3 * 0.5 * 3.8e-3, 1e-15);
}
