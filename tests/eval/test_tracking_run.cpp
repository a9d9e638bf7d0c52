// `carenav-eval tracking` end to end: the real recording (skipped when the shared
// data is missing) gives consistent outputs; missing and broken folders give the
// documented messages and exit codes.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string output;
};

Result run(const std::string& args) {
  Result r;
  const std::string cmd = std::string(CARENAV_EVAL_BIN) + " tracking " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(TrackingRun, RealRecordingGivesConsistentOutputs) {
  const fs::path data = fs::path(CARENAV_SHARED_DATA_DIR) / "laser" / "general_tracking_moving_1";
  if (!fs::is_regular_file(data / "scans.csv")) GTEST_SKIP() << "no data at " << data << ": skipped";
  const fs::path out = fs::temp_directory_path() / "carenav_tracking_run";
  fs::remove_all(out);
  const Result r = run("--quiet --sector all --data " + data.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"tracking.json", "tracking_run.json", "tracking.md", "ospa_general_tracking_moving_1.png",
                        "tracks_general_tracking_moving_1_phd_legs_clusters.png",
                        "tracks_general_tracking_moving_1_phd_legs.png", "tracks_general_tracking_moving_1_nn_kalman.png"})
    EXPECT_TRUE(fs::is_regular_file(out / f) && fs::file_size(out / f) > 0) << f;
  std::ifstream is(out / "tracking.json");
  const auto j = nlohmann::json::parse(is);
  ASSERT_EQ(j["datasets"].size(), 1u);
  const auto& d = j["datasets"][0];
  EXPECT_EQ(d["scans"], 873);
  EXPECT_EQ(d["annotated_scans"], 123);  // shared data README §3a
  EXPECT_EQ(d["annotations"], 153);
  EXPECT_EQ(d["tracking_frame"], "odom");
  EXPECT_EQ(d["anchors"].size(), 2u);
  ASSERT_EQ(d["trackers"].size(), 3u);
  for (const auto& t : d["trackers"]) {
    SCOPED_TRACE(t["tracker"].get<std::string>());
    const auto& m = t["clear_mot"];
    EXPECT_EQ(m["objects"], 153);
    EXPECT_EQ(m["matches"].get<int>() + m["misses"].get<int>(), 153);
    const double mota = 1.0 - (m["misses"].get<double>() + m["false_positives"].get<double>() +
                               m["id_switches"].get<double>()) / 153.0;
    EXPECT_NEAR(m["mota"].get<double>(), mota, 1e-12);
    if (m["matches"].get<int>() > 0) {
      EXPECT_LE(m["motp_m"].get<double>(), 0.75);
    }
    EXPECT_EQ(t["frames"].size(), 123u);
    int fp = 0, truths = 0;
    for (const auto& f : t["frames"]) {
      fp += f["false_positives"].get<int>();
      truths += f["truths"].get<int>();
      const auto& o = f["ospa_c1"];
      EXPECT_LE(o[0].get<double>(), 1.0 + 1e-12);
      EXPECT_NEAR(o[0].get<double>(), o[1].get<double>() + o[2].get<double>(), 1e-9);  // p = 1
    }
    EXPECT_EQ(fp, m["false_positives"].get<int>());
    EXPECT_EQ(truths, 153);
    EXPECT_EQ(t["scans"]["processed"], 873);
  }
  std::ifstream rs(out / "tracking_run.json");
  const auto run_json = nlohmann::json::parse(rs);
  ASSERT_EQ(run_json["datasets"][0]["processing"].size(), 3u);
  for (const auto& p : run_json["datasets"][0]["processing"]) {
    EXPECT_EQ(p["scans"], 873);
    EXPECT_GT(p["scans_per_s"].get<double>(), 0.0);
    EXPECT_LE(p["cpu_p50_us"].get<double>(), p["cpu_p99_us"].get<double>());
  }
  std::ifstream md(out / "tracking.md");
  std::stringstream ss;
  ss << md.rdbuf();
  EXPECT_NE(ss.str().find("| general_tracking_moving_1 | phd_legs_clusters |"), std::string::npos);
  EXPECT_NE(ss.str().find("-22.5 %"), std::string::npos);
  EXPECT_EQ(d["scored_sector_deg"], "all");

  // By default the benchmark's own window: -80 to 12 degrees (its launch file);
  // 20 of the 153 annotations lie outside it.
  const Result b = run("--quiet --tracker phd_legs_clusters --data " + data.string() + " --out " + out.string());
  ASSERT_EQ(b.status, 0) << b.output;
  std::ifstream bs(out / "tracking.json");
  const auto jb = nlohmann::json::parse(bs)["datasets"][0];
  EXPECT_EQ(jb["scored_sector_deg"], nlohmann::json::array({-80.0, 12.0}));
  EXPECT_EQ(jb["annotations_outside_sector"], 20);
  const auto& mb = jb["trackers"][0]["clear_mot"];
  EXPECT_EQ(mb["objects"], 133);
  EXPECT_EQ(mb["matches"].get<int>() + mb["misses"].get<int>(), 133);
  fs::remove_all(out);
}

TEST(TrackingRun, MissingFolderIsSkippedWithAMessage) {
  const Result r = run("--data /nonexistent/carenav_trk --out /tmp/carenav_trk_none");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("skipped /nonexistent/carenav_trk: no such data set folder"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists("/tmp/carenav_trk_none/tracking.json"));
}

TEST(TrackingRun, BrokenFolderNamesFileAndLine) {
  const fs::path dir = fs::temp_directory_path() / "carenav_trk_broken";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "scan_geometry.txt") << "frame_id: laser\nnum_ranges: 2\nangle_min: 0\nangle_increment: 0.1\n"
                                              "range_min: 0.1\nrange_max: 10\nscan_time: 0.1\n";
  std::ofstream(dir / "scans.csv") << "t_s,stamp_s,r0,r1\n1,1,1,1\n2,2,1\n";
  const Result r = run("--data " + dir.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("scans.csv:3: 1 ranges, scan_geometry.txt num_ranges = 2"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(TrackingRun, UnknownTrackerIsAUsageError) {
  const Result r = run("--tracker kalman");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--tracker kalman: must be phd_legs_clusters, phd_legs or nn_kalman"), std::string::npos);
}

}  // namespace
