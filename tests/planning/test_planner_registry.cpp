// Planner variants by name: the table, the unknown-name error, and what each adds.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "carenav/planning/critics/moving_obstacle_critic.hpp"
#include "carenav/planning/dwa.hpp"
#include "carenav/planning/planner_registry.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

TEST(PlannerRegistry, KnowsGdwaFirstAndGdwaMo) {
  const auto variants = planner_variants();
  ASSERT_GE(variants.size(), 2u);
  EXPECT_EQ(variants[0].name, "gdwa");  // the default
  EXPECT_EQ(PlannerConfig{}.variant, "gdwa");
  std::set<std::string> names;
  for (const auto& v : variants) {
    EXPECT_FALSE(v.description.empty()) << v.name;
    EXPECT_NE(v.configure, nullptr) << v.name;
    EXPECT_TRUE(names.insert(std::string(v.name)).second) << "duplicate " << v.name;
  }
  ASSERT_NE(find_planner_variant("gdwa"), nullptr);
  ASSERT_NE(find_planner_variant("gdwa-mo"), nullptr);
  EXPECT_FALSE(find_planner_variant("gdwa")->needs_people);
  EXPECT_TRUE(find_planner_variant("gdwa-mo")->needs_people);
  EXPECT_EQ(find_planner_variant("GDWA"), nullptr);
  EXPECT_EQ(find_planner_variant(""), nullptr);
  EXPECT_EQ(planner_variant_names(), "gdwa, gdwa-mo, pa, pa-beta");
}

TEST(PlannerRegistry, UnknownVariantIsAConfigErrorNamingKeyValueAndKnownNames) {
  const auto map = test::corridor_map(10.0, 3.0);
  PlannerConfig cfg;
  cfg.variant = "dwa-plus";
  try {
    Planner p(map, cfg);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("planner.variant = dwa-plus: must be one of: gdwa, gdwa-mo"), std::string::npos)
        << e.what();
  }
}

TEST(PlannerRegistry, MovingObstaclesHorizonMustFitTheDwaHorizon) {
  PlannerConfig cfg;
  cfg.moving_obstacles.horizon_s = 4.0;
  Validator v("planner");
  cfg.validate(v);
  ASSERT_EQ(v.issues().size(), 1u);
  EXPECT_EQ(v.issues()[0].key, "planner.moving_obstacles.horizon_s");
  EXPECT_NE(v.issues()[0].rule.find("must be <= dwa.horizon_s"), std::string::npos);
  cfg.moving_obstacles.horizon_s = 3.0;
  cfg.moving_obstacles.margin = -1.0;
  Validator w("planner");
  cfg.validate(w);
  ASSERT_EQ(w.issues().size(), 1u);
  EXPECT_EQ(w.issues()[0].key, "planner.moving_obstacles.margin");
}

TEST(PlannerRegistry, GdwaAddsNothingGdwaMoAddsTheMovingObstacleConstraint) {
  const auto map = test::corridor_map(10.0, 3.0);
  PlannerConfig cfg;
  Planner gdwa(map, cfg);
  EXPECT_EQ(gdwa.critics().find(MovingObstacleCritic::kName), nullptr);
  cfg.variant = "gdwa-mo";
  cfg.moving_obstacles.margin = 0.2;
  Planner mo(map, cfg);
  EXPECT_EQ(mo.critics().size(), gdwa.critics().size() + 1);
  const auto* c = dynamic_cast<const MovingObstacleCritic*>(mo.critics().find(MovingObstacleCritic::kName));
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->enabled());
  EXPECT_EQ(c->config().margin, 0.2);
  EXPECT_EQ(c->robot_radius(), cfg.footprint.radius);  // circumscribed radius
}

}  // namespace
}  // namespace carenav::planning
