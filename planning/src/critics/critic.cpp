#include "carenav/planning/critics/critic.hpp"

#include "carenav/core/validation.hpp"

namespace carenav::planning {

Critic& CriticRegistry::add(std::unique_ptr<Critic> critic) {
  if (!critic) throw ConfigError("critics: cannot add a null critic");
  if (critic->name().empty()) throw ConfigError("critics: a critic needs a non-empty name");
  if (find(critic->name())) throw ConfigError("critics: duplicate critic name '" + critic->name() + "'");
  critics_.push_back(std::move(critic));
  return *critics_.back();
}

Critic* CriticRegistry::find(std::string_view name) {
  for (auto& c : critics_) {
    if (c->name() == name) return c.get();
  }
  return nullptr;
}

const Critic* CriticRegistry::find(std::string_view name) const {
  for (const auto& c : critics_) {
    if (c->name() == name) return c.get();
  }
  return nullptr;
}

}  // namespace carenav::planning
