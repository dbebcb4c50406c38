// The one place of the DEM point's defaults: DemRveSettings{} is what
// MaterialSpec holds and what section rve declares, so a DemRvePoint built
// without settings (the unit tests') is the point the program builds.
#include "macro/dem_rve_point.h"
#include "macro/material_factory.h"
#include "macro/rve_parameters.h"
#include "micro/parameter_set.h"

#include <gtest/gtest.h>

using namespace mhbs;

TEST(DemRveSettings, TheDefaultsAreTheOnesTheProgramDeclares)
{
  const macro::DemRveSettings d;
  EXPECT_EQ(d.tangent, macro::TangentRefresh::initial);
  EXPECT_EQ(d.path, macro::NewtonPath::continue_trial);
  EXPECT_EQ(d.max_increment, 0.01);
  EXPECT_TRUE(macro::MaterialSpec{}.dem_rve == d);

  ParameterSet prm;
  macro::declare_rve_parameters(prm);
  EXPECT_EQ(prm.string("rve/tangent"), "initial");
  EXPECT_EQ(prm.string("rve/newton_path"), "continue");
  EXPECT_TRUE(macro::read_dem_rve_settings(prm) == d) << "the declared defaults read back";
}

TEST(DemRveSettings, EveryChoiceReadsBack)
{
  ParameterSet prm;
  macro::declare_rve_parameters(prm);
  prm.set("rve/tangent", "committed");
  prm.set("rve/newton_path", "rollback");
  prm.set("rve/max_strain_increment", "0.005");
  const macro::DemRveSettings s = macro::read_dem_rve_settings(prm);
  EXPECT_EQ(s.tangent, macro::TangentRefresh::committed);
  EXPECT_EQ(s.path, macro::NewtonPath::rollback);
  EXPECT_EQ(s.max_increment, 0.005);
  EXPECT_TRUE(s != macro::DemRveSettings{});
  EXPECT_STREQ(macro::tangent_refresh_name(s.tangent), "committed");
  EXPECT_STREQ(macro::newton_path_name(s.path), "rollback");
}

// rve/increment_solver: the program's default is static, an RveSpec built in
// code keeps the explicit DEM (the reference); `explicit` reads back into the
// RveSpec; any other value is the one-line InputError naming the
// parameter, the value and the choices.
TEST(RveParameters, IncrementSolverReadsBackAndABadValueIsOneLine)
{
  ParameterSet prm;
  macro::declare_rve_parameters(prm);
  EXPECT_EQ(prm.string("rve/increment_solver"), "static");
  EXPECT_EQ(micro::RveSpec{}.increment_solver, micro::IncrementSolver::explicit_dem);
  prm.set("rve/increment_solver", "explicit");
  EXPECT_EQ(prm.string("rve/increment_solver"), "explicit");
  std::string message;
  try
    {
      prm.set("rve/increment_solver", "implicit");
    }
  catch (const InputError &e)
    {
      message = e.what();
    }
  EXPECT_NE(message.find("rve/increment_solver"), std::string::npos) << message;
  EXPECT_NE(message.find("implicit"), std::string::npos) << message;
  EXPECT_NE(message.find("explicit|static"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}
