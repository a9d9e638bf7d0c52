#pragma once
// The local planner variants, selected by name (YAML planner.variant). Each entry says
// whether it needs people (positions and velocities in WorldSnapshot::people) and how
// it configures a Planner that already holds the built-in DWA critics. A new variant
// (e.g. the uncertainty-aware "pa") is one more entry in planner_registry.cpp.
#include <span>
#include <string>
#include <string_view>

namespace carenav::planning {

class Planner;
struct PlannerConfig;

struct PlannerVariant {
  std::string_view name;
  std::string_view description;
  bool needs_people = false;  ///< reads people's positions and velocities (perception must provide them)
  /// Adds and enables this variant's critics. Called by the Planner's constructor
  /// with its validated config. Not real-time safe.
  void (*configure)(Planner& planner, const PlannerConfig& cfg) = nullptr;
  /// planner.dwa.rollout "auto" means ramped rollouts (else constant ones: the
  /// thesis's GDWA baselines as published).
  bool ramp_rollouts = false;
};

/// Every known variant, the default ("gdwa") first.
std::span<const PlannerVariant> planner_variants();
/// nullptr for an unknown name.
const PlannerVariant* find_planner_variant(std::string_view name);
/// The known names, comma-separated, for messages: "gdwa, gdwa-mo".
std::string planner_variant_names();

}  // namespace carenav::planning
