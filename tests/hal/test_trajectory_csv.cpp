#include "carenav/hal/sim/trajectory_csv.hpp"

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

using test::expect_config_error;

class TrajectoryCsvTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::temp_dir(); }
  std::filesystem::path write(const std::string& body) {
    const auto p = dir_ / "people.csv";
    test::write_file(p, body);
    return p;
  }
  std::filesystem::path dir_;
};

const std::string kHead = "# comment\n# another\nt_s,id,x_m,y_m\n";

TEST_F(TrajectoryCsvTest, ParsesTracksSortedById) {
  const auto p = write(kHead + "0,7,1.0,2.0\n0,2,5,5\n0.4,7,1.4,2.0\n0.4,2.0,5,4.6\r\n\n0.8,7,1.8,2.25\n");
  const auto tracks = load_trajectory_csv(p);
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].id, 2);
  EXPECT_EQ(tracks[1].id, 7);
  ASSERT_EQ(tracks[1].t.size(), 3u);
  EXPECT_DOUBLE_EQ(tracks[1].t[2], 0.8);
  EXPECT_EQ(tracks[1].p[2], Eigen::Vector2d(1.8, 2.25));
  EXPECT_EQ(tracks[0].p[1], Eigen::Vector2d(5.0, 4.6));
}

TEST_F(TrajectoryCsvTest, BadRowsNameFileLineValueAndRule) {
  const std::string f = (dir_ / "people.csv").string();
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0,1,2\n")); },
                      {f + ":4:", "has 3 columns", "expected 4"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0,1,2,3\n0.4,1,2,3,4\n")); },
                      {f + ":5:", "more than 4 columns"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0,1,abc,3\n")); },
                      {f + ":4:", "x_m = 'abc'", "must be a number"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0,1,1.5x,3\n")); }, {f + ":4:", "x_m = '1.5x'"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0,1,2,nan\n")); },
                      {f + ":4:", "y_m = 'nan'", "must be finite"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "inf,1,2,3\n")); }, {f + ":4:", "t_s = 'inf'"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0,1,,3\n")); }, {f + ":4:", "x_m = ''"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0,1.5,2,3\n")); },
                      {f + ":4:", "id = '1.5", "must be an integer"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0.4,1,2,3\n0.8,2,2,3\n0.4,1,2,3\n")); },
                      {f + ":6:", "t_s = 0.4", "id 1", "increase strictly"});
  expect_config_error([&] { load_trajectory_csv(write(kHead + "0.4,1,2,3\n0.2,1,2,3\n")); },
                      {f + ":5:", "increase strictly"});
}

TEST_F(TrajectoryCsvTest, HeaderRules) {
  const std::string f = (dir_ / "people.csv").string();
  expect_config_error([&] { load_trajectory_csv(write("# c\n0,1,2,3\n")); },
                      {f + ":2:", "header = '0,1,2,3'", "must be the header 't_s,id,x_m,y_m'"});
  expect_config_error([&] { load_trajectory_csv(write("# only comments\n")); }, {f, "missing header"});
  expect_config_error([&] { load_trajectory_csv(dir_ / "absent.csv"); }, {"absent.csv", "not found"});
}

TEST(TrajectoryCsvSharedData, BiwiHotelLoads) {
  const auto p = std::filesystem::path(CARENAV_SHARED_DATA_DIR) / "pedestrians/biwi_hotel.csv";
  if (!std::filesystem::exists(p)) GTEST_SKIP() << "shared data not found: " << p;
  const auto tracks = load_trajectory_csv(p);
  // README §1: 6,543 rows, 389 ids, sample interval 0.4 s, 722.4 s long.
  EXPECT_EQ(tracks.size(), 389u);
  std::size_t rows = 0;
  double t_max = 0.0;
  for (const auto& tr : tracks) {
    rows += tr.t.size();
    t_max = std::max(t_max, tr.t.back());
    for (std::size_t i = 1; i < tr.t.size(); ++i) EXPECT_NEAR(tr.t[i] - tr.t[i - 1], 0.4, 1e-9);
  }
  EXPECT_EQ(rows, 6543u);
  EXPECT_NEAR(t_max, 722.4, 1e-9);
}

}  // namespace
}  // namespace carenav::hal::sim
