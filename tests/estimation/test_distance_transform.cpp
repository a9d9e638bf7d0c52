#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/estimation/obstacles/distance_transform.hpp"

namespace carenav::estimation {
namespace {

constexpr std::uint8_t kObstacle = 2;

/// Squared distance to the nearest obstacle by brute force, capped like DistanceTransform.
std::vector<int> brute_force(const std::vector<std::uint8_t>& cells, int w, int h, int cap) {
  std::vector<int> out(cells.size(), cap * cap + 1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int best = cap * cap + 1;
      // Anything farther than cap along an axis is beyond the cap anyway.
      for (int j = std::max(0, y - cap); j <= std::min(h - 1, y + cap); ++j) {
        for (int i = std::max(0, x - cap); i <= std::min(w - 1, x + cap); ++i) {
          if (cells[static_cast<std::size_t>(j * w + i)] != kObstacle) continue;
          best = std::min(best, (x - i) * (x - i) + (y - j) * (y - j));
        }
      }
      out[static_cast<std::size_t>(y * w + x)] = best;
    }
  }
  return out;
}

std::vector<std::uint8_t> random_cells(Rng& rng, int w, int h, double density) {
  std::vector<std::uint8_t> c(static_cast<std::size_t>(w * h));
  for (auto& v : c) v = rng.uniform() < density ? kObstacle : static_cast<std::uint8_t>(rng.uniform() < 0.5 ? 0 : 1);
  return c;
}

void expect_equal(const DistanceTransform& dt, const std::vector<int>& ref, int w, int h, const char* what) {
  int mismatches = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int want = ref[static_cast<std::size_t>(y * w + x)];
      if (dt.d2(x, y) != want && ++mismatches <= 5) {
        ADD_FAILURE() << what << ": cell (" << x << ", " << y << ") d2 " << dt.d2(x, y) << ", brute force " << want;
      }
    }
  }
  EXPECT_EQ(mismatches, 0) << what;
}

TEST(DistanceTransform, EqualsBruteForceOnRandomGrids) {
  Rng rng(11);
  for (int trial = 0; trial < 12; ++trial) {
    const int w = 8 + static_cast<int>(rng.uniform() * 50), h = 8 + static_cast<int>(rng.uniform() * 50);
    const int cap = 1 + static_cast<int>(rng.uniform() * 30);
    const double density = trial % 3 == 0 ? 0.002 : trial % 3 == 1 ? 0.02 : 0.2;
    const auto cells = random_cells(rng, w, h, density);
    DistanceTransform dt(w, h, cap);
    dt.compute(cells.data(), kObstacle);
    expect_equal(dt, brute_force(cells, w, h, cap), w, h, "full");
  }
}

TEST(DistanceTransform, EmptyGridIsFarEverywhere) {
  const std::vector<std::uint8_t> cells(20 * 10, 1);
  DistanceTransform dt(20, 10, 5);
  dt.compute(cells.data(), kObstacle);
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 20; ++x) EXPECT_EQ(dt.d2(x, y), dt.far());
  }
  EXPECT_EQ(dt.far(), 26);
}

/// Scrolls like ObstacleLayer::recentre: new(x, y) = old(x + dx, y + dy), free scrolled in.
std::vector<std::uint8_t> scrolled(const std::vector<std::uint8_t>& cells, int w, int h, int dx, int dy) {
  std::vector<std::uint8_t> moved(cells.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int sx = x + dx, sy = y + dy;
      if (sx >= 0 && sy >= 0 && sx < w && sy < h) {
        moved[static_cast<std::size_t>(y * w + x)] = cells[static_cast<std::size_t>(sy * w + sx)];
      }
    }
  }
  return moved;
}

/// Random edits, wall-like runs and scrolls (sometimes several between computes):
/// the incremental result must equal brute force after every compute().
void run_incremental(std::uint64_t seed, int w, int h, int cap, int steps) {
  Rng rng(seed);
  auto cells = random_cells(rng, w, h, 0.01);
  for (int x = 3; x < w - 3; ++x) cells[static_cast<std::size_t>((h / 3) * w + x)] = kObstacle;  // a wall
  DistanceTransform dt(w, h, cap);
  dt.compute(cells.data(), kObstacle);
  std::uint64_t recomputed = 0;
  for (int step = 0; step < steps; ++step) {
    const int edits = static_cast<int>(rng.uniform() * 6);
    for (int e = 0; e < edits; ++e) {
      const auto i = static_cast<std::size_t>(rng.uniform() * (w * h));
      cells[i] = cells[i] == kObstacle ? 1 : kObstacle;
    }
    if (rng.uniform() < 0.3) {  // a wall cell toggles, as range noise does
      const auto x = static_cast<std::size_t>(3 + rng.uniform() * (w - 6));
      auto& c = cells[static_cast<std::size_t>(h / 3 + 1) * static_cast<std::size_t>(w) + x];
      c = c == kObstacle ? 1 : kObstacle;
    }
    const int shifts = rng.uniform() < 0.25 ? 1 + static_cast<int>(rng.uniform() * 2) : 0;
    for (int k = 0; k < shifts; ++k) {
      const int dx = static_cast<int>(rng.uniform() * 7) - 3, dy = static_cast<int>(rng.uniform() * 7) - 3;
      cells = scrolled(cells, w, h, dx, dy);
      dt.shift(dx, dy);
      if (rng.uniform() < 0.5) {  // marks between a scroll and the compute
        const auto i = static_cast<std::size_t>(rng.uniform() * (w * h));
        cells[i] = kObstacle;
      }
    }
    dt.compute(cells.data(), kObstacle);
    recomputed += dt.cells_recomputed();
    expect_equal(dt, brute_force(cells, w, h, cap), w, h, "incremental");
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "seed " << seed << ": first failure at step " << step;
      return;
    }
  }
  // Small edits must cost much less than recomputing everything.
  EXPECT_LT(recomputed, static_cast<std::uint64_t>(steps) * static_cast<std::uint64_t>(w * h) / 3);
}

TEST(DistanceTransform, IncrementalEqualsBruteForceUnderEditsAndScrolls) {
  run_incremental(5, 61, 47, 9, 150);
  run_incremental(6, 40, 70, 25, 100);
  run_incremental(7, 100, 30, 3, 100);
}

TEST(DistanceTransform, LargeCapsUseTheLowerEnvelopeAndStayExact) {
  // Caps above the 16-bit search's limit take the Felzenszwalb–Huttenlocher path.
  Rng rng(13);
  for (const int cap : {126, 200, 253}) {
    const int w = 37, h = 29;
    const auto cells = random_cells(rng, w, h, 0.01);
    DistanceTransform dt(w, h, cap);
    dt.compute(cells.data(), kObstacle);
    expect_equal(dt, brute_force(cells, w, h, cap), w, h, "large cap");
  }
  run_incremental(21, 45, 33, 150, 40);
}

TEST(DistanceTransform, UnchangedInputRecomputesNothing) {
  Rng rng(2);
  const auto cells = random_cells(rng, 40, 30, 0.02);
  DistanceTransform dt(40, 30, 10);
  dt.compute(cells.data(), kObstacle);
  EXPECT_EQ(dt.cells_recomputed(), 40u * 30u);
  dt.compute(cells.data(), kObstacle);
  EXPECT_EQ(dt.cells_recomputed(), 0u);
}

TEST(DistanceTransform, RejectsBadSizes) {
  EXPECT_THROW(DistanceTransform(0, 10, 5), std::invalid_argument);
  EXPECT_THROW(DistanceTransform(10, 10, 254), std::invalid_argument);
}

}  // namespace
}  // namespace carenav::estimation
