#include <gtest/gtest.h>

#include <string>

#include "carenav/planning/dwa.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

TEST(PlannerConfig, DefaultsAreValid) {
  Validator v("planner");
  PlannerConfig{}.validate(v);
  EXPECT_TRUE(v.ok());
  EXPECT_EQ(DwaConfig{}.steps(), 30);
}

TEST(PlannerConfig, EveryIssueNamesKeyValueAndRule) {
  PlannerConfig c;
  c.dwa.nv = 0;
  c.dwa.horizon_s = 3.05;
  c.dwa.v_min = 0.1;
  c.dwa.acc_w = NAN;
  c.dwa.weight_heading = -1.0;
  c.global.max_path_points = 1;
  Validator v("planner");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 6u);
  EXPECT_EQ(v.issues()[0].key, "planner.global.max_path_points");
  EXPECT_EQ(v.issues()[1].key, "planner.dwa.nv");
  EXPECT_EQ(v.issues()[1].value, "0");
  EXPECT_EQ(v.issues()[1].rule, "must be in [1, 1000]");
  EXPECT_EQ(v.issues()[2].key, "planner.dwa.horizon_s");
  EXPECT_EQ(v.issues()[2].rule, "must be a whole multiple (>= 1) of dt_s");
  EXPECT_EQ(v.issues()[3].key, "planner.dwa.v_min");
  EXPECT_EQ(v.issues()[4].key, "planner.dwa.acc_w");
  EXPECT_EQ(v.issues()[4].value, "nan");
  EXPECT_EQ(v.issues()[5].key, "planner.dwa.weight_heading");
  try {
    Planner p(test::corridor_map(4.0, 2.0), c);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("PlannerConfig: planner.dwa.nv = 0: must be in [1, 1000]"), std::string::npos) << msg;
  }
}

TEST(PlannerConfig, UnknownRolloutIsNamed) {
  PlannerConfig c;
  c.dwa.rollout = "spline";
  Validator v("planner");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 1u);
  EXPECT_EQ(v.issues()[0].key, "planner.dwa.rollout");
  EXPECT_EQ(v.issues()[0].value, "spline");
  EXPECT_EQ(v.issues()[0].rule, "must be auto, constant or ramp");
  c.dwa.rollout = "ramp";
  Validator ok("planner");
  c.validate(ok);
  EXPECT_TRUE(ok.ok());
}

TEST(PlannerConfig, AutoRolloutIsTheVariantsChoice) {
  const auto map = test::corridor_map(4.0, 2.0);
  const auto ramp = [&](const char* variant, const char* rollout) {
    PlannerConfig c;
    c.variant = variant;
    c.dwa.rollout = rollout;
    return Planner(map, c).ramp_rollouts();
  };
  EXPECT_FALSE(ramp("gdwa", "auto"));  // the thesis's baselines as published
  EXPECT_FALSE(ramp("gdwa-mo", "auto"));
  EXPECT_TRUE(ramp("pa", "auto"));
  EXPECT_TRUE(ramp("pa-beta", "auto"));
  EXPECT_FALSE(ramp("pa", "constant"));
  EXPECT_TRUE(ramp("gdwa", "ramp"));
}

TEST(PlannerConfig, GlobalInflationMustCoverTheFootprint) {
  PlannerConfig c;
  c.footprint.polygon = {{0.4, -0.35}, {0.4, 0.35}, {-0.4, 0.35}, {-0.4, -0.35}};  // inscribed 0.35
  c.global.nf.robot_radius = 0.3;
  Validator v("planner");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 1u);
  EXPECT_EQ(v.issues()[0].key, "planner.global.nf.robot_radius");
  EXPECT_NE(v.issues()[0].rule.find("inscribed radius (0.350000 m)"), std::string::npos) << v.issues()[0].rule;
  c.global.nf.robot_radius = 0.35;
  Validator ok;
  c.validate(ok);
  EXPECT_TRUE(ok.ok());
}

TEST(PlannerConfig, BadFootprintIsReportedUnderItsKey) {
  PlannerConfig c;
  c.footprint.polygon = {{0.4, 0.0}, {0.0, 0.4}};
  Validator v("planner");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 1u);
  EXPECT_EQ(v.issues()[0].key, "planner.footprint.polygon");
}

}  // namespace
}  // namespace carenav::planning
