// OpenNI2 depth camera against OpenNI2's Dummy device, in a driver repository of
// its own so the machine's OpenNI2 set-up is neither needed nor touched.
//
// How this OpenNI2 (Debian 2.2.0.33) finds drivers: it reads /etc/openni2/OpenNI.ini
// (Debian's fixed path; Repository is unset there) and loads every lib*.so.0 in
// <directory of the loaded libOpenNI2.so.0>/OpenNI2/Drivers. There is no
// environment variable for the repository. So each test makes a temporary
// directory with a symlink to the real libOpenNI2.so.0 and
// OpenNI2/Drivers/libDummyDevice.so.0 → the real Dummy driver, and runs the
// probe program (openni2_dummy_probe.cpp) with LD_LIBRARY_PATH set to it. The
// Dummy device opens by URI "Dummy" only (it enumerates nothing) and streams
// 320 x 240 DEPTH_1_MM at 30 Hz: row 0 is 2000 mm, a moving disc near 1000 mm.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "carenav/hal/camera/openni2_depth.hpp"
#include "temp_dir.hpp"

extern char** environ;

namespace carenav::hal::camera {
namespace {

namespace fs = std::filesystem;

/// FNV-1a over names, symlink targets and contents of every entry under `root`.
std::string fingerprint(const fs::path& root) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const std::string& s) {
    for (char c : s) {
      h ^= static_cast<unsigned char>(c);
      h *= 1099511628211ull;
    }
    h ^= 0xff;
    h *= 1099511628211ull;
  };
  std::error_code ec;
  if (!fs::exists(root, ec)) return "absent";
  std::vector<fs::path> entries;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    entries.push_back(it->path());
  }
  std::sort(entries.begin(), entries.end());
  for (const auto& p : entries) {
    mix(p.string());
    if (fs::is_symlink(p, ec)) {
      mix("->" + fs::read_symlink(p, ec).string());
    } else if (fs::is_regular_file(p, ec)) {
      std::ifstream in(p, std::ios::binary);
      std::ostringstream os;
      os << in.rdbuf();
      mix(os.str());
    }
  }
  return std::to_string(h) + " (" + std::to_string(entries.size()) + " entries)";
}

struct ProbeResult {
  int exit_code = -1;
  std::string out;
  std::map<std::string, std::string> kv;  ///< key=value lines
  std::vector<std::string> frames;        ///< "frame ..." lines
};

/// Runs the probe with `args`; LD_LIBRARY_PATH=lib_dir when lib_dir is not empty.
ProbeResult run_probe(const std::vector<std::string>& args, const std::string& lib_dir) {
  ProbeResult r;
  std::vector<std::string> env_store;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "LD_LIBRARY_PATH=", 16) != 0) env_store.emplace_back(*e);
  }
  if (!lib_dir.empty()) env_store.push_back("LD_LIBRARY_PATH=" + lib_dir);
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_store{CARENAV_OPENNI2_PROBE};
  argv_store.insert(argv_store.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_store) argv.push_back(s.data());
  argv.push_back(nullptr);

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return r;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    ADD_FAILURE() << "cannot start " << argv[0] << ": " << std::strerror(rc);
    return r;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  char buf[4096];
  bool killed = false;
  for (;;) {
    pollfd p{fds[0], POLLIN, 0};
    const int n = poll(&p, 1, 200);
    if (n > 0) {
      const ssize_t got = read(fds[0], buf, sizeof buf);
      if (got <= 0) break;
      r.out.append(buf, static_cast<std::size_t>(got));
    }
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      killed = true;
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_FALSE(killed) << "probe timed out; output so far:\n" << r.out;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("frame ", 0) == 0) {
      r.frames.push_back(line);
    } else if (const auto eq = line.find('='); eq != std::string::npos && line.find(' ') > eq) {
      r.kv[line.substr(0, eq)] = line.substr(eq + 1);
    } else if (line.rfind("health ", 0) == 0) {
      r.kv["health"] = line.substr(7);
    }
  }
  return r;
}

/// Value of `key=` inside a space-separated line.
long long field(const std::string& line, const std::string& key) {
  const auto p = line.find(" " + key + "=");
  if (p == std::string::npos) {
    ADD_FAILURE() << "no " << key << " in: " << line;
    return -1;
  }
  return std::atoll(line.c_str() + p + key.size() + 2);
}

class OpenNI2Dummy : public ::testing::Test {
 protected:
  void SetUp() override {
    before_etc_ = fingerprint("/etc/openni2");
    const ProbeResult where = run_probe({"where"}, "");
    const auto it = where.kv.find("openni2_library");
    ASSERT_TRUE(it != where.kv.end() && it->second != "?") << "probe cannot locate libOpenNI2:\n" << where.out;
    system_lib_ = fs::canonical(it->second);
    system_drivers_ = system_lib_.parent_path() / "OpenNI2" / "Drivers";
    before_drivers_ = fingerprint(system_drivers_);
    const fs::path dummy = system_drivers_ / "libDummyDevice.so.0";
    if (!fs::exists(dummy)) GTEST_SKIP() << "OpenNI2's Dummy driver is not installed at " << dummy;

    fs::create_directories(repo_.path() / "OpenNI2" / "Drivers");
    fs::create_symlink(system_lib_, repo_.path() / "libOpenNI2.so.0");
    fs::create_symlink(dummy, repo_.path() / "OpenNI2" / "Drivers" / "libDummyDevice.so.0");
  }
  void TearDown() override {
    EXPECT_EQ(fingerprint("/etc/openni2"), before_etc_) << "the machine's OpenNI2 configuration changed";
    if (!system_drivers_.empty()) {
      EXPECT_EQ(fingerprint(system_drivers_), before_drivers_) << "the machine's OpenNI2 drivers changed";
    }
  }

  ProbeResult run(const std::vector<std::string>& args) {
    ProbeResult r = run_probe(args, repo_.path().string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    // The child used the isolated repository, not the machine's.
    EXPECT_EQ(r.kv["openni2_library"], (repo_.path() / "libOpenNI2.so.0").string()) << r.out;
    return r;
  }

  carenav::testing::TempDir repo_{"openni2"};
  fs::path system_lib_, system_drivers_;
  std::string before_etc_, before_drivers_;
};

TEST_F(OpenNI2Dummy, CopiesFramesWithIncreasingIndices) {
  const ProbeResult r = run({"Dummy", "320", "240", "30", "12", "1"});
  ASSERT_EQ(r.kv.at("open_ok"), "1") << r.out;
  EXPECT_EQ(r.kv.at("uri"), "Dummy");
  ASSERT_EQ(r.frames.size(), 12u) << r.out;
  long long prev_id = -1, prev_dev = -1, prev_host = -1;
  for (const auto& line : r.frames) {
    EXPECT_EQ(field(line, "w"), 320);
    EXPECT_EQ(field(line, "h"), 240);
    EXPECT_EQ(field(line, "cam"), 2);
    EXPECT_EQ(field(line, "px00"), 2000) << "the Dummy device's first row is 2000 mm";
    EXPECT_EQ(field(line, "px_last"), 2000);
    EXPECT_EQ(field(line, "fx"), 300);
    const long long id = field(line, "id");
    EXPECT_GT(id, prev_id) << line;
    // The Dummy device stamps frame k at k * 33 ms.
    EXPECT_EQ(field(line, "device_ns"), id * 33'000'000LL) << line;
    EXPECT_GT(field(line, "device_ns"), prev_dev);
    EXPECT_GE(field(line, "host_ns"), prev_host);
    prev_id = id;
    prev_dev = field(line, "device_ns");
    prev_host = field(line, "host_ns");
  }
  // Every index between the first and the last frame is either delivered or counted as a drop.
  const long long first = field(r.frames.front(), "id"), last = field(r.frames.back(), "id");
  const std::string h = " " + r.kv.at("health");
  EXPECT_EQ(field(h, "frames"), 12);
  EXPECT_EQ(field(h, "drops"), last - first + 1 - 12) << h;
  EXPECT_EQ(field(h, "errors"), 0) << h;
  EXPECT_EQ(r.kv.at("closed"), "1");
}

TEST_F(OpenNI2Dummy, AnyDeviceFindsNoneWithAClearError) {
  const ProbeResult r = run({"any", "320", "240", "30", "1", "1"});
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("no OpenNI2 depth camera found"), std::string::npos) << r.out;
}

TEST_F(OpenNI2Dummy, UnknownUriIsNamedInTheError) {
  const ProbeResult r = run({"carenav-no-such-camera", "320", "240", "30", "1", "1"});
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("cannot open OpenNI2 device \"carenav-no-such-camera\""), std::string::npos)
      << r.out;
}

TEST_F(OpenNI2Dummy, UnofferedModeListsTheOfferedOnes) {
  const ProbeResult r = run({"Dummy", "640", "480", "30", "1", "1"});
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("depth mode 640x480@30 DEPTH_1_MM not offered"), std::string::npos) << r.out;
  EXPECT_NE(r.kv.at("error").find("it offers: 320x240@30 DEPTH_1_MM"), std::string::npos) << r.out;
}

TEST_F(OpenNI2Dummy, NoFieldOfViewNeedsConfiguredIntrinsics) {
  const ProbeResult r = run({"Dummy", "320", "240", "30", "1", "0"});
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("reports no field of view"), std::string::npos) << r.out;
}

TEST(OpenNI2DepthCamera, EmptyRepositoryFailsToInitialiseClearly) {
  // A repository without drivers: OpenNI2's own message says where it looked.
  carenav::testing::TempDir repo("openni2_empty");
  const ProbeResult where = run_probe({"where"}, "");
  ASSERT_NE(where.kv.count("openni2_library"), 0u) << where.out;
  fs::create_directories(repo.path() / "OpenNI2" / "Drivers");
  fs::create_symlink(fs::canonical(where.kv.at("openni2_library")), repo.path() / "libOpenNI2.so.0");
  const ProbeResult r = run_probe({"Dummy", "320", "240", "30", "1", "1"}, repo.path().string());
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("OpenNI2 initialise failed"), std::string::npos) << r.out;
  EXPECT_NE(r.kv.at("error").find((repo.path() / "OpenNI2" / "Drivers").string()), std::string::npos) << r.out;
}

TEST(OpenNI2DepthCamera, ReadBeforeOpenIsAnErrorNotACrash) {
  OpenNI2DepthConfig cfg;
  cfg.width = 4;
  cfg.height = 3;
  OpenNI2DepthCamera cam(cfg);
  DepthFrame f = cam.make_frame();
  EXPECT_EQ(cam.read(f), OpenNI2DepthCamera::ReadResult::error);
  EXPECT_EQ(cam.health().errors, 1u);
  EXPECT_NE(cam.last_error().find("not open"), std::string_view::npos);
}

TEST(OpenNI2DepthCamera, ConfigValidation) {
  OpenNI2DepthConfig cfg;
  cfg.width = 0;
  cfg.intrinsics.fx = 500;  // fy missing
  Validator v;
  cfg.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "width");
  EXPECT_EQ(v.issues()[1].key, "intrinsics.fx");
}

}  // namespace
}  // namespace carenav::hal::camera
