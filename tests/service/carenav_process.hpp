#pragma once
// The carenav executable as a child process, with a chosen environment and
// its stdout+stderr in a file; killed (SIGKILL) and reaped if a test leaves it running.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace carenav::testing {

/// A copy of config/sim.yaml that works from any folder (absolute map path) and
/// uses normal scheduling: a shared test machine is no place for SCHED_FIFO.
inline std::filesystem::path write_test_config(const std::filesystem::path& dir) {
  std::ifstream in(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string yaml = ss.str();
  yaml = std::regex_replace(yaml, std::regex("\nmap: maps/"), "\nmap: " + std::string(CARENAV_SOURCE_DIR) + "/config/maps/");
  yaml = std::regex_replace(yaml, std::regex("priority: [0-9]+"), "priority: 0");
  const auto path = dir / "service-test.yaml";
  std::ofstream(path) << yaml;
  return path;
}

class CarenavProcess {
 public:
  /// env: extra NAME=VALUE entries; with_watchdog_pid adds WATCHDOG_PID=<child pid>.
  CarenavProcess(const std::vector<std::string>& args, const std::vector<std::string>& env,
                 const std::filesystem::path& output, bool with_watchdog_pid = false)
      : output_(output) {
    std::vector<std::string> argv_s{CARENAV_BIN};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);

    std::vector<std::string> env_s;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string kv = *e;
      if (kv.rfind("NOTIFY_SOCKET=", 0) == 0 || kv.rfind("WATCHDOG_", 0) == 0) continue;
      env_s.push_back(kv);
    }
    env_s.insert(env_s.end(), env.begin(), env.end());
    // The child writes its own PID into this slot: only async-signal-safe work after fork().
    if (with_watchdog_pid) env_s.push_back("WATCHDOG_PID=" + std::string(24, '\0'));
    std::vector<char*> envp;
    for (auto& e : env_s) envp.push_back(e.data());
    envp.push_back(nullptr);
    char* pid_slot = with_watchdog_pid ? envp[envp.size() - 2] + std::string("WATCHDOG_PID=").size() : nullptr;

    const int out = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_ = ::fork();
    if (pid_ == 0) {
      if (pid_slot != nullptr) {
        char digits[24];
        int n = 0;
        for (pid_t p = ::getpid(); p > 0; p /= 10) digits[n++] = static_cast<char>('0' + p % 10);
        for (int i = 0; i < n; ++i) pid_slot[i] = digits[n - 1 - i];
        pid_slot[n] = '\0';
      }
      ::dup2(out, 1);
      ::dup2(out, 2);
      ::execve(argv[0], argv.data(), envp.data());
      ::_exit(127);
    }
    ::close(out);
  }
  ~CarenavProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }
  CarenavProcess(const CarenavProcess&) = delete;
  CarenavProcess& operator=(const CarenavProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool started() const { return pid_ > 0; }
  void signal(int sig) const { ::kill(pid_, sig); }

  /// Waits up to timeout_s for the exit. Returns the exit code, 128+N for death by
  /// signal N, or -1 on timeout (the process is then still running).
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      if (std::chrono::steady_clock::now() >= end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  std::string output() const {
    std::ifstream in(output_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  /// Waits up to timeout_s until the output contains `text`.
  bool wait_for_output(const std::string& text, double timeout_s) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      if (output().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

 private:
  std::filesystem::path output_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

}  // namespace carenav::testing
