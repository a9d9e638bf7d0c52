// config/carenav.service: systemd-analyze verify (with ExecStart pointing at the
// built binary, since verify checks that the executable exists), the settings
// the controller's behaviour relies on, and the security exposure.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>

#include "carenav/rt/cli.hpp"

namespace carenav {
namespace {

struct Run {
  int code;
  std::string output;
};

Run shell(const std::string& cmd) {
  FILE* f = popen((cmd + " 2>&1").c_str(), "r");
  if (f == nullptr) return {-1, "popen failed"};
  std::string out;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), f) != nullptr) out += buf.data();
  const int st = pclose(f);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string read_unit(const std::string& name = "carenav.service") {
  return read_text(std::string(CARENAV_SOURCE_DIR) + "/config/" + name);
}

bool have_systemd_analyze() { return shell("command -v systemd-analyze").code == 0; }

// The unit's executable in this build ("" when that target is not built).
std::string built_binary(const std::string& unit) {
  if (unit == "carenav.service") return CARENAV_BIN;
  if (unit == "carenav-canbus.service") return CARENAV_CANBUS_BIN;
  if (unit == "carenav-drive-emulator.service") return CARENAV_DRIVE_EMULATOR_BIN;
  return {};
}

const char* const kUnits[] = {"carenav.service", "carenav-canbus.service", "carenav-drive-emulator.service"};

// Copies of our units in a fresh folder (they refer to each other), ExecStart
// on the built binaries (/bin/true for one not built); path() is the one under test.
class UnitCopy {
 public:
  explicit UnitCopy(const std::string& name = "carenav.service") : name_(name) {
    dir_ = std::filesystem::temp_directory_path() / ("carenav-unit-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    for (const std::string u : kUnits) {
      const std::string bin = built_binary(u).empty() ? "/bin/true" : built_binary(u);
      std::ofstream(dir_ / u) << std::regex_replace(read_unit(u), std::regex("\nExecStart=/usr/bin/[a-z-]+ "),
                                                    "\nExecStart=" + bin + " ");
    }
  }
  ~UnitCopy() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::filesystem::path path() const { return dir_ / name_; }

 private:
  std::string name_;
  std::filesystem::path dir_;
};

class EveryUnit : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryUnit, SystemdAnalyzeVerifyIsClean) {
  if (!have_systemd_analyze()) GTEST_SKIP() << "systemd-analyze not installed (Debian package systemd): unit not verified";
  if (built_binary(GetParam()).empty()) GTEST_SKIP() << GetParam() << ": its executable is not built here";
  UnitCopy unit(GetParam());
  const auto r = shell("systemd-analyze verify --man=no " + unit.path().string());
  EXPECT_EQ(r.code, 0) << r.output;
  // verify also loads the units ours refers to (multi-user.target, ...) and may
  // complain about the host's; only lines about ours (named carenav*) count.
  std::istringstream lines(r.output);
  for (std::string l; std::getline(lines, l);) {
    EXPECT_EQ(l.find("carenav"), std::string::npos) << "systemd-analyze verify: " << l;
  }
}

INSTANTIATE_TEST_SUITE_P(Units, EveryUnit,
                         ::testing::Values("carenav.service", "carenav-canbus.service",
                                           "carenav-drive-emulator.service"),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           std::string n = param_info.param.substr(0, param_info.param.find('.'));
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

TEST(UnitFile, VerifyCatchesABrokenUnit) {
  // The check above can fail: a typo'd key is reported against our unit.
  if (!have_systemd_analyze()) GTEST_SKIP() << "systemd-analyze not installed";
  UnitCopy unit;
  std::ofstream(unit.path(), std::ios::app) << "\n[Service]\nWatchdogSecs=3s\n";
  const auto r = shell("systemd-analyze verify --man=no " + unit.path().string());
  EXPECT_NE(r.output.find("carenav.service"), std::string::npos) << r.output;
}

TEST(UnitFile, SettingsTheControllerReliesOn) {
  const std::string unit = read_unit();
  for (const char* line : {"Type=notify", "NotifyAccess=main", "Restart=on-failure", "KillSignal=SIGTERM",
                           "RestrictRealtime=no", "NoNewPrivileges=yes", "ProtectSystem=strict",
                           "ExecStart=/usr/bin/carenav --config /etc/carenav/carenav.yaml --realtime"}) {
    EXPECT_NE(unit.find(std::string("\n") + line), std::string::npos) << line;
  }
  // Configuration errors must not restart in a loop: the unit names main's exit code.
  EXPECT_NE(unit.find("\nRestartPreventExitStatus=" + std::to_string(rt::kExitUsage) + "\n"), std::string::npos);
  // A watchdog, and one the 1 Hz on_healthy pings (rate-limited to half the period) can feed.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(unit, m, std::regex("\nWatchdogSec=([0-9]+)s\n")));
  EXPECT_GE(std::stoi(m[1].str()), 3);
  ASSERT_TRUE(std::regex_search(unit, m, std::regex("\nTimeoutStopSec=([0-9]+)s\n")));
  EXPECT_GE(std::stoi(m[1].str()), 5);  // the wheel ramp-down and the report
}

TEST(UnitFile, SecurityExposureStaysLow) {
  if (!have_systemd_analyze()) GTEST_SKIP() << "systemd-analyze not installed";
  UnitCopy unit;
  if (shell("systemd-analyze security --help | grep -q -- --offline").code != 0) {
    GTEST_SKIP() << "this systemd-analyze has no `security --offline` (systemd < 250)";
  }
  // Exit status is non-zero above the threshold (exposure x10); 2.3 today.
  const auto r = shell("systemd-analyze security --offline=yes --threshold=30 --no-pager " + unit.path().string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("Overall exposure level for carenav.service"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace carenav
