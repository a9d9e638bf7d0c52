// carenav-eval train-legs: deterministic from its options and seed, and the
// model it writes loads into the detector's flat forest.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "carenav/core/validation.hpp"
#include "carenav/eval/train_legs.hpp"
#include "carenav/estimation/people/leg_forest.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;

std::string bytes(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::string s(static_cast<std::size_t>(fs::file_size(f)), '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

TrainLegsOptions small(const fs::path& out) {
  TrainLegsOptions o;
  o.data_dir = CARENAV_SHARED_DATA_DIR;
  o.out = out;
  o.sim_seconds = 4.0;
  o.trees = 5;
  o.max_per_class = 300;
  return o;
}

TEST(TrainLegs, SameSeedSameModelFile) {
  if (!fs::is_directory(fs::path(CARENAV_SHARED_DATA_DIR) / "laser" / "demo_stationary_simple_environment"))
    GTEST_SKIP() << "shared data not found";
  const fs::path dir = fs::temp_directory_path() / ("carenav-trainlegs-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto a = train_legs(small(dir / "a.yml.gz"));
  const auto b = train_legs(small(dir / "b.yml.gz"));
  EXPECT_GT(a.positives, 50u);
  EXPECT_GT(a.negatives_real, 50u);
  EXPECT_EQ(a.positives, b.positives);
  EXPECT_EQ(a.test_accuracy, b.test_accuracy);
  EXPECT_GT(a.test_accuracy, 0.6);
  EXPECT_EQ(bytes(dir / "a.yml.gz"), bytes(dir / "b.yml.gz"));
  const auto forest = estimation::people::LegForest::load(dir / "a.yml.gz", estimation::people::kLegFeatureCount);
  EXPECT_EQ(forest.trees(), 5u);
  // Another seed, another model.
  auto o = small(dir / "c.yml.gz");
  o.seed = 2;
  (void)train_legs(o);
  EXPECT_NE(bytes(dir / "a.yml.gz"), bytes(dir / "c.yml.gz"));
  // With the stationary recording's passers-by as legs too.
  auto p = small(dir / "d.yml.gz");
  p.real_positives = true;
  const auto d = train_legs(p);
  EXPECT_EQ(a.positives_real, 0u);
  EXPECT_GT(d.positives_real, 10u);
  fs::remove_all(dir);
}

TEST(TrainLegs, MissingNegativesFolderIsAConfigError) {
  auto o = small(fs::temp_directory_path() / "never.yml.gz");
  o.negatives = "/nonexistent/recording";
  try {
    (void)train_legs(o);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    // Either the trajectories (no shared data here) or the negatives folder is named.
    EXPECT_TRUE(m.find("/nonexistent/recording: no such data set folder") != std::string::npos ||
                m.find("pedestrians") != std::string::npos)
        << m;
  }
}

}  // namespace
}  // namespace carenav::eval
