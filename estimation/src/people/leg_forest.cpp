#include "carenav/estimation/people/leg_forest.hpp"

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <string>

#include "carenav/core/validation.hpp"

namespace carenav::estimation::people {

LegForest LegForest::from_nodes(std::vector<Node> nodes, std::vector<std::int32_t> roots, std::size_t features) {
  LegForest f;
  f.nodes_ = std::move(nodes);
  f.roots_ = std::move(roots);
  f.features_ = features;
  f.check("leg forest");
  return f;
}

void LegForest::check(const std::string& source) const {
  if (roots_.empty()) throw ConfigError(source + ": the forest has no trees");
  const auto n = static_cast<std::int32_t>(nodes_.size());
  auto bad = [&](std::int32_t i) { return i < 0 || i >= n; };
  for (const std::int32_t r : roots_)
    if (bad(r)) throw ConfigError(source + ": tree root " + std::to_string(r) + " outside the " + std::to_string(n) + " nodes");
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& d = nodes_[i];
    if (d.var < 0) continue;
    if (static_cast<std::size_t>(d.var) >= features_)
      throw ConfigError(source + ": node " + std::to_string(i) + " splits on feature " + std::to_string(d.var) +
                        ", the model has " + std::to_string(features_));
    // Children come after their parent in the flat array, so every walk ends.
    if (bad(d.left) || bad(d.right) || d.left <= static_cast<std::int32_t>(i) || d.right <= static_cast<std::int32_t>(i))
      throw ConfigError(source + ": node " + std::to_string(i) + " has children outside the forest or before it");
  }
}

LegForest LegForest::load(const std::filesystem::path& file, std::size_t expected_features) {
  const std::string src = "leg classifier model " + file.string();
  if (!std::filesystem::is_regular_file(file)) throw ConfigError(src + ": no such file");
  cv::Ptr<cv::ml::RTrees> rt;
  try {
    rt = cv::ml::RTrees::load(file.string());
  } catch (const cv::Exception& e) {
    throw ConfigError(src + ": cannot be read as an OpenCV RTrees model (" + e.msg + ")");
  }
  if (rt.empty() || !rt->isTrained() || !rt->isClassifier())
    throw ConfigError(src + ": not a trained OpenCV RTrees classifier (carenav-eval train-legs writes one)");
  if (static_cast<std::size_t>(rt->getVarCount()) != expected_features)
    throw ConfigError(src + ": the model has " + std::to_string(rt->getVarCount()) + " features, the detector computes " +
                      std::to_string(expected_features) + " (retrain with carenav-eval train-legs)");
  if (!rt->getSubsets().empty()) throw ConfigError(src + ": categorical splits are not supported");
  const auto& cn = rt->getNodes();
  const auto& cs = rt->getSplits();
  LegForest f;
  f.features_ = expected_features;
  // Depth-first copy of each tree with children after their parent.
  struct Item { int cv; std::int32_t slot; };
  std::vector<Item> stack;
  for (const int root : rt->getRoots()) {
    if (root < 0 || static_cast<std::size_t>(root) >= cn.size()) throw ConfigError(src + ": bad tree root");
    f.roots_.push_back(static_cast<std::int32_t>(f.nodes_.size()));
    f.nodes_.emplace_back();
    stack.push_back({root, f.roots_.back()});
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      const cv::ml::DTrees::Node& c = cn[static_cast<std::size_t>(it.cv)];
      Node& out = f.nodes_[static_cast<std::size_t>(it.slot)];
      out.value = static_cast<float>(c.value);
      if (c.split < 0) {
        if (c.value != 0.0 && c.value != 1.0)
          throw ConfigError(src + ": leaf class " + std::to_string(c.value) +
                            ": the model must have classes 0 (not a leg) and 1 (leg)");
        continue;
      }
      if (static_cast<std::size_t>(c.split) >= cs.size() || c.left < 0 || c.right < 0 ||
          static_cast<std::size_t>(c.left) >= cn.size() || static_cast<std::size_t>(c.right) >= cn.size())
        throw ConfigError(src + ": node with a split or child out of range");
      const cv::ml::DTrees::Split& s = cs[static_cast<std::size_t>(c.split)];
      if (s.varIdx < 0 || static_cast<std::size_t>(s.varIdx) >= expected_features)
        throw ConfigError(src + ": split on feature " + std::to_string(s.varIdx));
      if (f.nodes_.size() > 50'000'000) throw ConfigError(src + ": too many nodes (a cycle?)");
      const auto l = static_cast<std::int32_t>(f.nodes_.size());
      f.nodes_.emplace_back();
      f.nodes_.emplace_back();
      Node& o = f.nodes_[static_cast<std::size_t>(it.slot)];  // emplace_back may have moved it
      o.var = s.varIdx;
      o.threshold = s.c;
      // OpenCV: val <= c goes left, unless the split is inversed.
      o.left = s.inversed ? l + 1 : l;
      o.right = s.inversed ? l : l + 1;
      stack.push_back({c.right, l + 1});
      stack.push_back({c.left, l});
    }
  }
  f.check(src);
  return f;
}

double LegForest::probability(std::span<const float> x) const {
  if (roots_.empty() || x.size() < features_) return 0.0;
  std::size_t votes = 0;
  for (const std::int32_t root : roots_) {
    std::int32_t i = root;
    // Children have larger indices than their parent (check()), so this ends.
    while (nodes_[static_cast<std::size_t>(i)].var >= 0) {
      const Node& d = nodes_[static_cast<std::size_t>(i)];
      i = x[static_cast<std::size_t>(d.var)] <= d.threshold ? d.left : d.right;
    }
    if (nodes_[static_cast<std::size_t>(i)].value == 1.0f) ++votes;
  }
  return static_cast<double>(votes) / static_cast<double>(roots_.size());
}

}  // namespace carenav::estimation::people
