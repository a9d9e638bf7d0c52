#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/planning/distance_transform.hpp"

namespace carenav::planning {
namespace {

TEST(DistanceTransform, MatchesBruteForceOnRandomGrids) {
  Rng rng(42);
  for (int trial = 0; trial < 5; ++trial) {
    const int w = 23 + trial * 7, h = 17 + trial * 5;
    std::vector<std::uint8_t> blocked(static_cast<std::size_t>(w * h));
    for (auto& b : blocked) b = rng.uniform() < 0.03 ? 1 : 0;
    blocked[0] = 1;
    std::vector<float> out(blocked.size());
    euclidean_distance_transform(blocked, w, h, out);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        double best = std::numeric_limits<double>::infinity();
        for (int yy = 0; yy < h; ++yy) {
          for (int xx = 0; xx < w; ++xx) {
            if (blocked[static_cast<std::size_t>(yy * w + xx)]) best = std::min(best, std::hypot(x - xx, y - yy));
          }
        }
        ASSERT_NEAR(out[static_cast<std::size_t>(y * w + x)], best, 1e-4) << "cell " << x << "," << y;
      }
    }
  }
}

TEST(DistanceTransform, NoBlockedCellGivesInfinity) {
  std::vector<std::uint8_t> blocked(12, 0);
  std::vector<float> out(12);
  euclidean_distance_transform(blocked, 4, 3, out);
  for (float d : out) EXPECT_TRUE(std::isinf(d));
}

TEST(DistanceTransform, RejectsMismatchedSizes) {
  std::vector<std::uint8_t> blocked(12, 0);
  std::vector<float> out(11);
  EXPECT_THROW(euclidean_distance_transform(blocked, 4, 3, out), std::invalid_argument);
  EXPECT_THROW(euclidean_distance_transform(blocked, 0, 3, out), std::invalid_argument);
}

}  // namespace
}  // namespace carenav::planning
