#pragma once
// The eval tests' per-test scratch folder: <temp>/<prefix>-<pid>-<test name>, made
// empty before the test and removed after it (so parallel ctest runs never share one).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace carenav::eval::test_support {

/// The whole file as bytes ("" if it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

class ScratchDirTest : public ::testing::Test {
 protected:
  explicit ScratchDirTest(const std::string& prefix)
      : dir_(std::filesystem::temp_directory_path() /
             (prefix + "-" + std::to_string(::getpid()) + "-" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~ScratchDirTest() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  /// Writes `text` to dir_/name and returns the path.
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
#ifdef CARENAV_EVAL_BIN
  /// Runs carenav-eval with `args` (stdout to dir_/stdout.txt); the exit status,
  /// stderr in `err`.
  int run(const std::string& args, std::string* err = nullptr) const {
    const std::filesystem::path e = dir_ / "stderr.txt";
    const std::string cmd = std::string(CARENAV_EVAL_BIN) + " " + args + " > " + (dir_ / "stdout.txt").string() +
                            " 2> " + e.string();
    const int status = std::system(cmd.c_str());
    if (err != nullptr) *err = slurp(e);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
#endif
  std::filesystem::path dir_;
};

}  // namespace carenav::eval::test_support
