#pragma once
// An OpenNI2 driver repository of a test's own: a temporary directory with
// symlinks to the real libOpenNI2.so.0 and OpenNI2/Drivers/libDummyDevice.so.0,
// and a probe program run as a child with LD_LIBRARY_PATH pointing at it (this
// OpenNI2 loads drivers from next to the libOpenNI2 it was loaded from; there is
// no environment variable). /etc/openni2 and the machine's drivers are hashed
// before and after each test: they must not change.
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

#include "../hal/camera/temp_dir.hpp"

extern char** environ;

namespace carenav::testing {

/// FNV-1a over names, symlink targets and contents of every entry under `root`.
inline std::string tree_fingerprint(const std::filesystem::path& root) {
  namespace fs = std::filesystem;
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
  std::map<std::string, std::string> kv;  ///< key=value lines, and "health ..." as kv["health"]
  std::vector<std::string> records;       ///< lines starting with the record prefix ("frame ", "sample ")
};

/// Runs `probe` with `args` (stdout captured; SIGKILL after `timeout`);
/// LD_LIBRARY_PATH=lib_dir when lib_dir is not empty.
inline ProbeResult run_probe(const std::string& probe, const std::vector<std::string>& args,
                             const std::string& lib_dir, const std::string& record_prefix,
                             std::chrono::seconds timeout) {
  ProbeResult r;
  std::vector<std::string> env_store;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "LD_LIBRARY_PATH=", 16) != 0) env_store.emplace_back(*e);
  }
  if (!lib_dir.empty()) env_store.push_back("LD_LIBRARY_PATH=" + lib_dir);
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_store{probe};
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
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  char buf[4096];
  bool killed = false;
  for (;;) {
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, 200) > 0) {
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
    if (line.rfind(record_prefix, 0) == 0) {
      r.records.push_back(line);
    } else if (line.rfind("health ", 0) == 0) {
      r.kv["health"] = line.substr(7);
    } else if (const auto eq = line.find('='); eq != std::string::npos && line.find(' ') > eq) {
      r.kv[line.substr(0, eq)] = line.substr(eq + 1);
    }
  }
  return r;
}

/// Value of `key=` inside a space-separated line.
inline long long field(const std::string& line, const std::string& key) {
  const std::string l = " " + line;
  const auto p = l.find(" " + key + "=");
  if (p == std::string::npos) {
    ADD_FAILURE() << "no " << key << " in: " << line;
    return -1;
  }
  return std::atoll(l.c_str() + p + key.size() + 2);
}

/// Fixture base: the isolated repository with the Dummy driver (skips when the
/// Dummy driver is not installed).
class OpenNI2Sandbox : public ::testing::Test {
 protected:
  OpenNI2Sandbox(std::string probe, const std::string& tag, std::string record_prefix, std::chrono::seconds timeout)
      : probe_(std::move(probe)), record_prefix_(std::move(record_prefix)), timeout_(timeout), repo_(tag) {}

  void SetUp() override {
    namespace fs = std::filesystem;
    before_etc_ = tree_fingerprint("/etc/openni2");
    const ProbeResult where = run_unisolated({"where"});
    const auto it = where.kv.find("openni2_library");
    ASSERT_TRUE(it != where.kv.end() && it->second != "?") << "probe cannot locate libOpenNI2:\n" << where.out;
    system_lib_ = fs::canonical(it->second);
    system_drivers_ = system_lib_.parent_path() / "OpenNI2" / "Drivers";
    before_drivers_ = tree_fingerprint(system_drivers_);
    const fs::path dummy = system_drivers_ / "libDummyDevice.so.0";
    if (!fs::exists(dummy)) GTEST_SKIP() << "OpenNI2's Dummy driver is not installed at " << dummy;

    fs::create_directories(repo_.path() / "OpenNI2" / "Drivers");
    fs::create_symlink(system_lib_, repo_.path() / "libOpenNI2.so.0");
    fs::create_symlink(dummy, repo_.path() / "OpenNI2" / "Drivers" / "libDummyDevice.so.0");
  }
  void TearDown() override {
    EXPECT_EQ(tree_fingerprint("/etc/openni2"), before_etc_) << "the machine's OpenNI2 configuration changed";
    if (!system_drivers_.empty()) {
      EXPECT_EQ(tree_fingerprint(system_drivers_), before_drivers_) << "the machine's OpenNI2 drivers changed";
    }
  }

  /// Runs the probe in the isolated repository; it must exit 0 and have loaded
  /// the repository's libOpenNI2, not the machine's.
  ProbeResult run(const std::vector<std::string>& args) {
    ProbeResult r = run_probe(probe_, args, repo_.path().string(), record_prefix_, timeout_);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_EQ(r.kv["openni2_library"], (repo_.path() / "libOpenNI2.so.0").string()) << r.out;
    return r;
  }
  /// Runs the probe with no LD_LIBRARY_PATH (the machine's OpenNI2).
  ProbeResult run_unisolated(const std::vector<std::string>& args) {
    return run_probe(probe_, args, "", record_prefix_, timeout_);
  }

  std::string probe_, record_prefix_;
  std::chrono::seconds timeout_;
  TempDir repo_;
  std::filesystem::path system_lib_, system_drivers_;
  std::string before_etc_, before_drivers_;
};

}  // namespace carenav::testing
