#pragma once
// carenav-laser-emulator as a separate process on loopback, for the device tests:
// port 0 picks a free port (the emulator prints it); a given port restarts an
// emulator where a killed one was. Killed and reaped in the destructor.
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace carenav::testing {

class LaserEmulatorProcess {
 public:
  /// Simulated UTM-30LX (1081 beams, 40 Hz) in the ward map, noise-free.
  explicit LaserEmulatorProcess(int port = 0, std::vector<std::string> extra = {}) {
    const std::string map = (std::filesystem::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml").string();
    std::vector<std::string> argv_s = {CARENAV_LASER_EMULATOR, "--port", std::to_string(port), "--map", map,
                                       "--pose", "1.5,10.0,0.3", "--noise-sigma", "0", "--dropout", "0"};
    argv_s.insert(argv_s.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    // "listening on port N" (up to 30 s: the simulator precomputes its map field).
    std::string text;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (pid_ > 0 && text.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline) {
      pollfd p{fds[0], POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      char buf[128];
      const ssize_t n = read(fds[0], buf, sizeof buf);
      if (n <= 0) break;
      text.append(buf, static_cast<std::size_t>(n));
    }
    close(fds[0]);
    if (std::sscanf(text.c_str(), "listening on port %d", &port_) != 1) port_ = 0;
  }
  ~LaserEmulatorProcess() { kill_now(); }
  LaserEmulatorProcess(const LaserEmulatorProcess&) = delete;
  LaserEmulatorProcess& operator=(const LaserEmulatorProcess&) = delete;

  int port() const { return port_; }
  /// SIGKILL and reap: the device sees the connection die without a goodbye.
  void kill_now() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

}  // namespace carenav::testing
