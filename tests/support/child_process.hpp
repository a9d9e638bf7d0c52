#pragma once
// A program run as a child process for process-level tests (hardware-in-loop,
// service): argv and extra environment, stdout+stderr into a file, signals, a
// bounded wait, and SIGKILL + reap if the test leaves it running.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace carenav::testing {

class ChildProcess {
 public:
  /// Starts `program` with `args`; `env` entries (NAME=VALUE) are added to this
  /// process's environment minus the entries starting with one of `unset_prefixes`.
  /// A non-empty `child_pid_var` adds `child_pid_var=<the child's own PID>` (as
  /// systemd sets WATCHDOG_PID): only the child knows it, so it is written after fork().
  ChildProcess(const std::string& program, const std::vector<std::string>& args, const std::filesystem::path& output,
               const std::vector<std::string>& env = {}, const std::vector<std::string>& unset_prefixes = {},
               const std::string& child_pid_var = {})
      : output_(output) {
    std::vector<std::string> argv_s{program};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_s;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string kv = *e;
      bool drop = false;
      for (const auto& p : unset_prefixes) drop = drop || kv.rfind(p, 0) == 0;
      if (!drop) env_s.push_back(kv);
    }
    env_s.insert(env_s.end(), env.begin(), env.end());
    // Room for the digits; the child fills them in.
    if (!child_pid_var.empty()) env_s.push_back(child_pid_var + "=" + std::string(24, '\0'));
    std::vector<char*> envp;
    for (auto& e : env_s) envp.push_back(e.data());
    envp.push_back(nullptr);
    char* pid_slot = child_pid_var.empty() ? nullptr : envp[envp.size() - 2] + child_pid_var.size() + 1;

    const int out = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_ = ::fork();
    if (pid_ == 0) {
      // Only async-signal-safe work between fork() and execve().
      if (pid_slot != nullptr) write_decimal(pid_slot, ::getpid());
      ::setpgid(0, 0);  // its own group: a test's kill never reaches ctest
      ::dup2(out, 1);
      ::dup2(out, 2);
      ::execve(argv[0], argv.data(), envp.data());
      ::_exit(127);
    }
    ::close(out);
  }
  ~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool started() const { return pid_ > 0; }
  void signal(int sig) const {
    if (pid_ > 0 && !reaped_) ::kill(pid_, sig);
  }
  bool running() {
    if (pid_ <= 0 || reaped_) return false;
    return wait(0.0) == -1;
  }

  /// Waits up to timeout_s for the exit. Returns the exit code, 128+N for death by
  /// signal N, or -1 on timeout (the process is then still running).
  int wait(double timeout_s) {
    if (reaped_) return status_;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return status_;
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

  /// Waits up to timeout_s until the output contains `text`; false if the process
  /// exited or the time ran out first.
  bool wait_for_output(const std::string& text, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      if (output().find(text) != std::string::npos) return true;
      if (!running()) return output().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

 private:
  // `p` as decimal digits and a terminating NUL into `out` (room for 24): no allocation.
  static void write_decimal(char* out, pid_t p) {
    char digits[24];
    int n = 0;
    for (; p > 0; p /= 10) digits[n++] = static_cast<char>('0' + p % 10);
    for (int i = 0; i < n; ++i) out[i] = digits[n - 1 - i];
    out[n] = '\0';
  }

  std::filesystem::path output_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = -1;
};

}  // namespace carenav::testing
