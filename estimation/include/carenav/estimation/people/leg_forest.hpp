#pragma once
// A random forest leg classifier in flat, preallocated arrays. The model is
// trained and saved by OpenCV (cv::ml::RTrees, `carenav-eval train-legs`) and
// read here once, at configuration time, into plain node arrays: prediction is
// a tree walk per tree, with no allocation and no OpenCV call in the loop
// (cv::ml's predict allocates per call).
//
// Classes: 1 = leg, anything else = not a leg. probability() is the fraction of
// the trees whose leaf says leg (OpenCV's vote count divided by the tree count).
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace carenav::estimation::people {

class LegForest {
 public:
  struct Node {
    float threshold = 0.0f;     ///< ordered split: go left when x[var] <= threshold
    std::int32_t var = -1;      ///< feature index; -1 for a leaf
    std::int32_t left = -1;     ///< node indices in the flat array
    std::int32_t right = -1;
    float value = 0.0f;         ///< leaf class (1 = leg)
  };

  LegForest() = default;

  /// Reads an OpenCV RTrees model file (`.yml`, `.yml.gz`, `.xml`) and flattens
  /// it. Throws ConfigError naming the file for a missing, unreadable or corrupt
  /// file, a model that is not a trained two-class classification forest, a
  /// categorical split, or a feature count other than `expected_features`. Not
  /// real-time safe.
  static LegForest load(const std::filesystem::path& file, std::size_t expected_features);

  /// Builds from explicit nodes (tests): `roots` index `nodes`. Throws
  /// ConfigError for an index out of range, a cycle or a feature >= features.
  static LegForest from_nodes(std::vector<Node> nodes, std::vector<std::int32_t> roots, std::size_t features);

  /// Fraction of trees voting leg for `x` (size features()). Real-time safe.
  double probability(std::span<const float> x) const;

  std::size_t trees() const { return roots_.size(); }
  std::size_t nodes() const { return nodes_.size(); }
  std::size_t features() const { return features_; }
  bool empty() const { return roots_.empty(); }

 private:
  void check(const std::string& source) const;

  std::vector<Node> nodes_;
  std::vector<std::int32_t> roots_;
  std::size_t features_ = 0;
};

}  // namespace carenav::estimation::people
