#include "carenav/planning/planner_registry.hpp"

#include <array>
#include <memory>

#include "carenav/planning/critics/collision_probability_critic.hpp"
#include "carenav/planning/critics/moving_obstacle_critic.hpp"
#include "carenav/planning/dwa.hpp"

namespace carenav::planning {
namespace {

void configure_gdwa(Planner& /*planner*/, const PlannerConfig& /*cfg*/) {}

void configure_gdwa_mo(Planner& planner, const PlannerConfig& cfg) {
  // The circumscribed radius: a polygon robot is checked as the disc around it.
  planner.add_critic(std::make_unique<MovingObstacleCritic>(cfg.moving_obstacles, cfg.footprint.radius,
                                                            cfg.dwa.nv * cfg.dwa.nw, cfg.dwa.steps()));
}

void add_collision_probability(Planner& planner, const PlannerConfig& cfg, bool marginal) {
  planner.add_critic(std::make_unique<CollisionProbabilityCritic>(cfg.collision_probability, marginal, cfg.footprint,
                                                                  cfg.dwa.nv * cfg.dwa.nw, cfg.dwa.steps(), cfg.dwa.dt_s));
}
void configure_pa(Planner& planner, const PlannerConfig& cfg) { add_collision_probability(planner, cfg, true); }
void configure_pa_beta(Planner& planner, const PlannerConfig& cfg) { add_collision_probability(planner, cfg, false); }

constexpr std::array kVariants{
    PlannerVariant{"gdwa", "DWA on the navigation function; people only as laser marks in the costmap", false,
                   &configure_gdwa},
    PlannerVariant{"gdwa-mo",
                   "GDWA+MO: gdwa that also rejects trajectories meeting people predicted at constant velocity", true,
                   &configure_gdwa_mo},
    PlannerVariant{"pa",
                   "probabilistic: scores each candidate by its collision probability with people whose intention "
                   "(beta) is marginalised, plus static obstacles under pose uncertainty",
                   true, &configure_pa, true},
    PlannerVariant{"pa-beta", "pa with one fixed beta (planner.collision_probability.beta)", true, &configure_pa_beta,
                   true},
};

}  // namespace

std::span<const PlannerVariant> planner_variants() { return kVariants; }

const PlannerVariant* find_planner_variant(std::string_view name) {
  for (const auto& v : kVariants) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

std::string planner_variant_names() {
  std::string s;
  for (const auto& v : kVariants) {
    if (!s.empty()) s += ", ";
    s += v.name;
  }
  return s;
}

}  // namespace carenav::planning
