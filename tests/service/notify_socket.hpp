#pragma once
// The service manager's end of sd_notify(3) for tests: an AF_UNIX datagram
// socket bound in a fresh temporary folder. Messages are split into their
// KEY=VALUE lines, in arrival order.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace carenav::testing {

class NotifySocket {
 public:
  explicit NotifySocket(const std::string& tag) {
    dir_ = std::filesystem::temp_directory_path() / ("carenav-" + tag + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "notify").string();
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path_.size() >= sizeof(addr.sun_path)) throw std::runtime_error("socket path too long: " + path_);
    std::memcpy(addr.sun_path, path_.c_str(), path_.size() + 1);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
      throw std::runtime_error("bind " + path_ + ": " + std::strerror(errno));
    }
  }
  ~NotifySocket() {
    if (fd_ >= 0) ::close(fd_);
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  const std::string& path() const { return path_; }
  const std::filesystem::path& dir() const { return dir_; }

  /// One datagram, waiting up to timeout_ms (0: only what is already queued,
  /// which is exact for a local datagram socket: sendmsg() has queued it on return).
  /// Empty when nothing came.
  std::string receive(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return {};
    std::array<char, 4096> buf{};
    const ssize_t n = ::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT);
    if (n <= 0) return {};
    return std::string(buf.data(), static_cast<std::size_t>(n));
  }

  /// Receives until a line equal to `line` (or, with prefix, starting with it)
  /// arrives or timeout_s passes; every line seen is appended to `seen`.
  bool wait_for(const std::string& line, double timeout_s, std::vector<std::string>& seen, bool prefix = false) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      const std::string msg = receive(100);
      bool hit = false;
      std::size_t start = 0;
      while (start < msg.size()) {
        std::size_t nl = msg.find('\n', start);
        if (nl == std::string::npos) nl = msg.size();
        const std::string l = msg.substr(start, nl - start);
        if (!l.empty()) {
          seen.push_back(l);
          if (prefix ? l.rfind(line, 0) == 0 : l == line) hit = true;
        }
        start = nl + 1;
      }
      if (hit) return true;
    }
    return false;
  }

 private:
  std::filesystem::path dir_;
  std::string path_;
  int fd_ = -1;
};

}  // namespace carenav::testing
