// `carenav-eval motion` on the real ETH/UCY files (skipped with a message when
// the shared data is missing): exit status, output files, and the consistency
// of motion.json; a second run gives a byte-identical motion.json.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

TEST(MotionData, RealPedestrianFilesGiveConsistentResults) {
  const fs::path dir = fs::path(CARENAV_SHARED_DATA_DIR) / "pedestrians";
  std::string files;
  for (const char* f : {"biwi_eth.csv", "biwi_hotel.csv", "crowds_zara01.csv"}) {
    if (!fs::exists(dir / f)) GTEST_SKIP() << "shared data missing: " << (dir / f);
    files += " " + (dir / f).string();
  }
  const fs::path out = fs::temp_directory_path() / ("carenav-motion-data-" + std::to_string(::getpid()));
  fs::remove_all(out);
  auto run = [&](const fs::path& o) {
    const std::string cmd = std::string(CARENAV_EVAL_BIN) + " motion --quiet --data" + files + " --out " + o.string() +
                            " 2> " + (out.string() + ".err");
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  ASSERT_EQ(run(out), 0) << slurp(out.string() + ".err");
  const auto j = nlohmann::json::parse(slurp(out / "motion.json"));
  ASSERT_EQ(j["files"].size(), 3u);
  const std::vector<std::string> models = {"cv", "beta-0.61", "beta-1.59", "marginal", "marginal-history", "stationary"};
  for (const auto& f : j["files"]) {
    const std::string name = f["name"];
    const double dt = f["dt_s"];
    EXPECT_NEAR(dt, name == "biwi_eth" ? 2.0 / 3.0 : 0.4, 2e-3) << name;
    EXPECT_EQ(f["off_grid_pairs"], 0) << name;
    const std::size_t horizons = name == "biwi_eth" ? 7 : 12;
    std::size_t pairs = 0;
    for (const auto& h : f["models"]["cv"]["horizons"]) pairs += h["n"].get<std::size_t>();
    EXPECT_EQ(pairs, f["pairs"].get<std::size_t>()) << name;
    for (const auto& m : models) {
      const auto& mj = f["models"][m];
      ASSERT_EQ(mj["horizons"].size(), horizons) << name << " " << m;
      // The fit maximises the likelihood: never worse than the default q.
      EXPECT_LE(mj["nll_fit"].get<double>(), mj["nll_default"].get<double>() + 1e-12) << name << " " << m;
      EXPECT_GT(mj["q_fit"].get<double>(), 1e-4) << name << " " << m;
      EXPECT_LT(mj["q_fit"].get<double>(), 1e2) << name << " " << m;
      for (std::size_t k = 0; k < horizons; ++k) {
        const auto& h = mj["horizons"][k];
        EXPECT_EQ(h["n"], f["models"]["cv"]["horizons"][k]["n"]) << name << " " << m;
        EXPECT_NEAR(h["horizon_s"].get<double>(), static_cast<double>(k + 1) * dt, 1e-9);
        if (k == 0) {
          EXPECT_DOUBLE_EQ(h["ade"].get<double>(), h["fde"].get<double>());
        }
        EXPECT_LE(h["ade"].get<double>(), h["fde"].get<double>() * 1.5 + 1e-9);
        for (const char* at : {"at_fit", "at_default"}) {
          const double c1 = h[at]["cover1sigma"], c2 = h[at]["cover2sigma"];
          EXPECT_GE(c1, 0.0);
          EXPECT_LE(c1, c2);
          EXPECT_LE(c2, 1.0);
          EXPECT_TRUE(h[at]["nll"].is_number()) << name << " " << m << " " << at;
        }
      }
    }
    // Fewer pairs the further ahead (tracks end).
    const auto& hs = f["models"]["cv"]["horizons"];
    EXPECT_GT(hs[0]["n"].get<int>(), hs[horizons - 1]["n"].get<int>());
    for (const char* suffix : {"_ade.png", "_calibration.png"}) {
      EXPECT_TRUE(fs::exists(out / ("motion_" + name + suffix))) << name << suffix;
    }
  }
  for (const auto& m : models) EXPECT_TRUE(j["pooled"][m]["q_fit"].is_number()) << m;
  // The β posterior explains these pedestrians better than the prior (1.03 against
  // 1.80 nats on 2026-12-25): most of them keep walking.
  EXPECT_LT(j["pooled"]["marginal-history"]["nll_fit"].get<double>(), j["pooled"]["marginal"]["nll_fit"].get<double>());
  ASSERT_EQ(j["kstudy"]["rows"].size(), 5u);
  const std::string md = slurp(out / "motion.md");
  EXPECT_NE(md.find("## Fitted q"), std::string::npos);
  EXPECT_NE(md.find("## biwi_eth"), std::string::npos);
  // Deterministic: the same inputs give the same bytes.
  const fs::path out2 = out.string() + "-again";
  ASSERT_EQ(run(out2), 0);
  EXPECT_EQ(slurp(out / "motion.json"), slurp(out2 / "motion.json"));
  std::error_code ec;
  fs::remove_all(out, ec);
  fs::remove_all(out2, ec);
  fs::remove(out.string() + ".err", ec);
}

}  // namespace
