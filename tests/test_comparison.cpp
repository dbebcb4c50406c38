// macro::Comparison without a mesh run: the variant grammar, the reference
// choice, the parameter hooks and the closed-form rows.
#include "macro/comparison.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs;
using macro::parse_comparison_variants;

TEST(Comparison, VariantsParseModelFittedMarginAndRefinements)
{
  const auto v = parse_comparison_variants(" mohr_coulomb@2, adaptive/fitted:0.4@1 ,closed_form/fitted,elastic", 3);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].model, "mohr_coulomb");
  EXPECT_EQ(v[0].refinements, 2u);
  EXPECT_FALSE(std::isfinite(v[0].margin));
  EXPECT_EQ(v[1].text, "adaptive/fitted:0.4@1");
  EXPECT_TRUE(v[1].fitted);
  EXPECT_DOUBLE_EQ(v[1].margin, 0.4);
  EXPECT_EQ(v[1].directory(), "adaptive-fitted_0.4@1");
  EXPECT_TRUE(v[2].closed_form());
  EXPECT_TRUE(v[2].fitted);
  EXPECT_EQ(v[3].refinements, 3u); // the default
}

TEST(Comparison, MalformedVariantsAreRefused)
{
  for (const char *bad : {"", "mohr_coulomb@9", "elastic:0.5", "adaptive:1.5", "closed_form@1", "granite",
                          "mohr_coulomb/tuned", "elastic@1, elastic@1"})
    EXPECT_THROW(parse_comparison_variants(bad, 1), InputError) << bad;
}

TEST(Comparison, AnUnknownReferenceIsRefusedBeforeAnyRun)
{
  EXPECT_THROW(
      macro::Comparison(macro::WellboreParameters(), parse_comparison_variants("elastic@0", 0), "dem_rve@1", {}),
      InputError);
}

TEST(Comparison, TheFittedConstantsAreReadOnceAndEveryVariantIsCompleted)
{
  int                    reads = 0, completed = 0;
  macro::ComparisonHooks h;
  h.fitted_constants = [&] {
    ++reads;
    return macro::WellboreParameters().material.constants;
  };
  h.complete_parameters = [&](const macro::ComparisonVariant &, macro::WellboreParameters &) { ++completed; };
  macro::Comparison c(macro::WellboreParameters(),
                      parse_comparison_variants("mohr_coulomb/fitted@0, elastic@0, elastic/fitted@0", 0), "auto", h);
  EXPECT_EQ(reads, 1);
  EXPECT_EQ(completed, 3);
}

TEST(Comparison, ClosedFormOnlyRowsAreTheirOwnReference)
{
  macro::Comparison c(macro::WellboreParameters(), parse_comparison_variants("closed_form", 0), "auto", {});
  c.run();
  const auto rows = c.rows();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(c.analytic());
  EXPECT_EQ(c.reference_name(), "closed_form");
  EXPECT_TRUE(c.reference_failure().empty());
  EXPECT_EQ(rows[0].status, "ok");
  EXPECT_FALSE(rows[0].speedup); // no mesh, no solve
  ASSERT_TRUE(rows[0].wall_displacement);
  EXPECT_GT(*rows[0].wall_displacement, 0.0);
  EXPECT_EQ(rows[0].error_wall_displacement, 0.0);
}
