#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "carenav/tracking_metrics/clear_mot.hpp"
#include "carenav/tracking_metrics/ospa.hpp"

namespace carenav::tracking_metrics {
namespace {

using V = Eigen::Vector2d;

TEST(Ospa, KnownAnswers) {
  std::vector<V> x{{0.0, 0.0}}, y{{3.0, 0.0}};
  auto r = ospa(x, y, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(r.ospa, 1.0);  // cut off at c
  EXPECT_DOUBLE_EQ(r.localisation, 1.0);
  EXPECT_DOUBLE_EQ(r.cardinality, 0.0);

  y = {{0.5, 0.0}, {10.0, 10.0}};
  r = ospa(x, y, 1.0, 1.0);
  EXPECT_NEAR(r.localisation, 0.25, 1e-12);
  EXPECT_NEAR(r.cardinality, 0.5, 1e-12);
  EXPECT_NEAR(r.ospa, 0.75, 1e-12);
  EXPECT_NEAR(ospa(y, x, 1.0, 1.0).ospa, 0.75, 1e-12);  // symmetric

  x = {{0.0, 0.0}, {1.0, 0.0}};
  y = {{1.1, 0.0}, {0.1, 0.0}};  // the best assignment crosses the list order
  EXPECT_NEAR(ospa(x, y, 1.0, 1.0).ospa, 0.1, 1e-12);
  y = {{0.0, 0.3}, {1.0, 0.4}};
  EXPECT_NEAR(ospa(x, y, 0.75, 2.0).ospa, std::sqrt(0.125), 1e-12);

  EXPECT_DOUBLE_EQ(ospa({}, {}, 1.0, 1.0).ospa, 0.0);
  x = {{0.0, 0.0}};
  r = ospa(x, {}, 0.75, 1.0);
  EXPECT_DOUBLE_EQ(r.ospa, 0.75);
  EXPECT_DOUBLE_EQ(r.cardinality, 0.75);
  EXPECT_DOUBLE_EQ(r.localisation, 0.0);
}

TEST(ClearMot, HandMadeSequence) {
  ClearMot mot(0.75);
  // Frame 1: two people tracked, one false track.
  auto f = mot.add_frame(std::vector<LabelledPoint>{{100, V(0, 0)}, {200, V(5, 0)}},
                         std::vector<LabelledPoint>{{1, V(0.1, 0)}, {2, V(5.2, 0)}, {3, V(10, 10)}});
  EXPECT_EQ(f.correct, 2u);
  EXPECT_EQ(f.false_positives, 1u);
  EXPECT_EQ(f.misses, 0u);
  EXPECT_NEAR(f.distance_sum, 0.3, 1e-12);
  // Frame 2: the tracks swapped people: two ID switches.
  f = mot.add_frame(std::vector<LabelledPoint>{{100, V(0, 0)}, {200, V(5, 0)}},
                    std::vector<LabelledPoint>{{1, V(4.9, 0)}, {2, V(0.05, 0)}});
  EXPECT_EQ(f.id_switches, 2u);
  EXPECT_EQ(f.correct, 0u);
  // Frame 3: a newcomer picked up by a new track: correct; the others keep their new matches.
  f = mot.add_frame(std::vector<LabelledPoint>{{100, V(0, 0)}, {200, V(5, 0)}, {300, V(8, 0)}},
                    std::vector<LabelledPoint>{{2, V(0, 0)}, {1, V(5, 0)}, {4, V(8.5, 0)}});
  EXPECT_EQ(f.correct, 3u);
  EXPECT_EQ(f.id_switches, 0u);
  // Frame 4: person 100 now followed by a new track: a switch (the truth was matched before).
  // Person 200 and 300 are missed, track 9 is too far (0.8 m > 0.75 m) from 300.
  f = mot.add_frame(std::vector<LabelledPoint>{{100, V(0, 0)}, {200, V(5, 0)}, {300, V(8, 0)}},
                    std::vector<LabelledPoint>{{5, V(0.2, 0)}, {9, V(8.8, 0)}});
  EXPECT_EQ(f.id_switches, 1u);
  EXPECT_EQ(f.misses, 2u);
  EXPECT_EQ(f.false_positives, 1u);
  const auto& t = mot.totals();
  EXPECT_EQ(t.objects, 10u);
  EXPECT_EQ(t.matches, 8u);
  EXPECT_EQ(t.id_switches, 3u);
  EXPECT_EQ(t.false_positives, 2u);
  EXPECT_EQ(t.misses, 2u);
  EXPECT_EQ(t.correct + t.id_switches + t.misses, t.objects);
  EXPECT_NEAR(t.mota(), 1.0 - 7.0 / 10.0, 1e-12);
  EXPECT_NEAR(t.motp(), 1.15 / 8.0, 1e-12);
}

TEST(ClearMot, PreviousMatchIsKeptOverACheaperOne) {
  ClearMot mot;
  mot.add_frame(std::vector<LabelledPoint>{{1, V(0, 0)}}, std::vector<LabelledPoint>{{7, V(0.1, 0)}});
  // Minimum cost alone would pair 7 with 2 (0.05 m) and 8 with 1 (0 m); the protocol
  // keeps 7 ↔ 1 (0.45 m, under the threshold) and pairs 8 with 2 (0.5 m).
  const auto f = mot.add_frame(std::vector<LabelledPoint>{{1, V(0, 0)}, {2, V(0.5, 0)}},
                               std::vector<LabelledPoint>{{7, V(0.45, 0)}, {8, V(0.0, 0)}});
  EXPECT_EQ(f.correct, 2u);
  EXPECT_EQ(f.id_switches, 0u);
  EXPECT_NEAR(f.distance_sum, 0.95, 1e-12);
}

TEST(ClearMot, EmptyFrames) {
  ClearMot mot;
  const auto f = mot.add_frame({}, {});
  EXPECT_EQ(f.objects, 0u);
  EXPECT_TRUE(std::isnan(mot.totals().mota()));
  EXPECT_TRUE(std::isnan(mot.totals().motp()));
  mot.add_frame(std::vector<LabelledPoint>{{1, V(0, 0)}}, {});
  EXPECT_DOUBLE_EQ(mot.totals().mota(), 0.0);
}

}  // namespace
}  // namespace carenav::tracking_metrics
