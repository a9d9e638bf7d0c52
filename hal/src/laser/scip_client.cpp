#include "carenav/hal/laser/scip_client.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace carenav::hal::laser {

ScipClient::ScipClient(ScipClientConfig cfg) : session_(std::move(cfg)) {
  backoff_ = from_seconds(session_.config().backoff_initial_s);
  in_addr a{};
  if (inet_pton(AF_INET, session_.config().host.c_str(), &a) != 1)
    throw ConfigError("laser client: host = " + session_.config().host + ": must be a dotted IPv4 address");
}

ScipClient::~ScipClient() { close(); }

TimeNs ScipClient::now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void ScipClient::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  link_ = Link::kDisconnected;
}

void ScipClient::drop(TimeNs t, const char* reason) {
  auto& c = session_.counters();
  if (link_ == Link::kConnected) ++c.disconnects;
  session_.fail(reason);
  std::snprintf(c.last_error.data(), c.last_error.size(), "%s", reason);
  close();
  next_attempt_ = t + backoff_;
  const auto grown = static_cast<TimeNs>(static_cast<double>(backoff_) * session_.config().backoff_factor);
  backoff_ = std::min(grown, from_seconds(session_.config().backoff_max_s));
}

void ScipClient::begin_connect(TimeNs t) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    ++session_.counters().connect_failures;
    drop(t, "socket() failed");
    return;
  }
  const int one = 1;
  setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(session_.config().port));
  inet_pton(AF_INET, session_.config().host.c_str(), &addr.sin_addr);
  const int rc = ::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  if (rc == 0) {
    finish_connect(t);
  } else if (errno == EINPROGRESS) {
    link_ = Link::kConnecting;
    connect_started_ = t;
  } else {
    ++session_.counters().connect_failures;
    drop(t, "connect refused");
  }
}

void ScipClient::finish_connect(TimeNs t) {
  link_ = Link::kConnected;
  auto& c = session_.counters();
  ++c.connects;
  if (ever_connected_) ++c.reconnects;
  ever_connected_ = true;
  scans_at_connect_ = c.scans;
  session_.start(t);
}

void ScipClient::flush() {
  while (fd_ >= 0 && !session_.output().empty()) {
    const auto out = session_.output();
    const ssize_t n = ::send(fd_, out.data(), out.size(), MSG_NOSIGNAL);
    if (n > 0) {
      session_.consumed(static_cast<std::size_t>(n));
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      return;  // socket full: retried next poll
    } else {
      drop(now(), "send failed");
      return;
    }
  }
}

void ScipClient::poll(int timeout_ms, ScanSink& sink) {
  TimeNs t = now();
  if (link_ == Link::kDisconnected) {
    if (t < next_attempt_) {
      const TimeNs wait = std::min<TimeNs>(next_attempt_ - t, from_millis(timeout_ms));
      timespec ts{static_cast<time_t>(wait / kNsPerSecond), static_cast<long>(wait % kNsPerSecond)};
      nanosleep(&ts, nullptr);
      return;
    }
    begin_connect(t);
    if (link_ == Link::kDisconnected) return;
  }

  pollfd p{fd_, 0, 0};
  if (link_ == Link::kConnecting) p.events = POLLOUT;
  else p.events = static_cast<short>(POLLIN | (session_.output().empty() ? 0 : POLLOUT));
  const int rc = ::poll(&p, 1, timeout_ms);
  t = now();
  if (rc < 0 && errno != EINTR) {
    drop(t, "poll failed");
    return;
  }

  if (link_ == Link::kConnecting) {
    if (rc > 0) {
      int err = 0;
      socklen_t len = sizeof err;
      getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len);
      if (err != 0) {
        ++session_.counters().connect_failures;
        drop(t, "connect refused");
        return;
      }
      finish_connect(t);
    } else if (t - connect_started_ > from_seconds(session_.config().connect_timeout_s)) {
      ++session_.counters().connect_failures;
      drop(t, "connect timed out");
      return;
    } else {
      return;
    }
  }

  if (rc > 0 && (p.revents & (POLLIN | POLLHUP | POLLERR))) {
    char buf[8192];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n > 0) {
        session_.receive(std::string_view(buf, static_cast<std::size_t>(n)), t, sink);
        if (static_cast<std::size_t>(n) < sizeof buf) break;
      } else if (n == 0) {
        drop(t, "connection closed by the device");
        return;
      } else if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
        break;
      } else {
        drop(t, "recv failed");
        return;
      }
    }
  }
  if (session_.counters().scans > scans_at_connect_) backoff_ = from_seconds(session_.config().backoff_initial_s);
  if (!session_.check(t)) {
    char reason[96];
    std::snprintf(reason, sizeof reason, "%s", session_.counters().last_error.data());
    drop(t, reason);
    return;
  }
  flush();
}

}  // namespace carenav::hal::laser
