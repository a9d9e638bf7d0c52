#include "carenav/rt/thread_settings.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ostream>

namespace carenav::rt {

namespace {

constexpr std::size_t kMaxThreadName = 15;  // 16 bytes with the terminator

// strerror_r exists in a GNU (returns char*) and an XSI (returns int) flavour.
[[maybe_unused]] const char* pick_strerror(int, const char* buf) { return buf; }
[[maybe_unused]] const char* pick_strerror(const char* s, const char*) { return s; }
std::string error_text(int err) {
  char buf[128] = {};
  return pick_strerror(strerror_r(err, buf, sizeof buf), buf);
}

void add_refusal(ApplyResult& r, const std::string& text) {
  if (!r.message.empty()) r.message += "; ";
  r.message += text;
  r.ok = false;
}

std::string join_cpus(const std::vector<int>& cpus) {
  std::string s;
  for (const int c : cpus) s += (s.empty() ? "" : ",") + std::to_string(c);
  return s;
}

}  // namespace

void ThreadSettings::validate(Validator& v) const {
  v.check(name.size() <= kMaxThreadName, "name", name, "must be at most 15 characters (Linux thread name limit)");
  v.check(priority >= 0 && priority <= 99, "priority", priority,
          "must be 0 (SCHED_OTHER) or 1..99 (SCHED_FIFO)");
  for (std::size_t i = 0; i < cpus.size(); ++i) {
    v.check(cpus[i] >= 0 && cpus[i] < CPU_SETSIZE, "cpus[" + std::to_string(i) + "]", cpus[i],
            "must be a CPU number in 0.." + std::to_string(CPU_SETSIZE - 1));
    v.check(std::count(cpus.begin(), cpus.end(), cpus[i]) == 1, "cpus[" + std::to_string(i) + "]", cpus[i],
            "must not be listed twice");
  }
}

void ProcessSettings::validate(Validator&) const {}  // a bool has no invalid value

ApplyResult apply_thread_settings(const ThreadSettings& s) {
  ApplyResult r;
  const std::string who = "thread '" + (s.name.empty() ? std::string("unnamed") : s.name) + "'";
  const pthread_t self = pthread_self();

  if (!s.name.empty()) {
    const std::string name = s.name.substr(0, kMaxThreadName);
    if (const int err = pthread_setname_np(self, name.c_str()); err != 0)
      add_refusal(r, "thread name refused for " + who + " (pthread_setname_np: " + error_text(err) +
                         "); running with the inherited name");
  }

  // Priority 0 asks for SCHED_OTHER explicitly, so a thread started from a
  // SCHED_FIFO parent does not inherit real-time scheduling by accident.
  // Any other value goes to the kernel as is: it is the judge of what is allowed.
  sched_param param{};
  param.sched_priority = s.priority;
  const int policy = s.priority == 0 ? SCHED_OTHER : SCHED_FIFO;
  if (const int err = pthread_setschedparam(self, policy, &param); err != 0) {
    if (policy == SCHED_FIFO)
      add_refusal(r, "real-time scheduling refused for " + who + " (SCHED_FIFO " + std::to_string(s.priority) +
                         ": " + error_text(err) + "); running with normal scheduling");
    else
      add_refusal(r, "normal scheduling refused for " + who + " (SCHED_OTHER: " + error_text(err) +
                         "); running with the inherited scheduling");
  }

  if (!s.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    bool in_range = true;
    for (const int c : s.cpus) {
      if (c < 0 || c >= CPU_SETSIZE) {
        in_range = false;
        break;
      }
      CPU_SET(static_cast<std::size_t>(c), &set);
    }
    const std::string what = "CPU affinity refused for " + who + " (CPUs " + join_cpus(s.cpus) + ": ";
    if (!in_range)
      add_refusal(r, what + "outside 0.." + std::to_string(CPU_SETSIZE - 1) + "); running on any CPU");
    else if (const int err = pthread_setaffinity_np(self, sizeof set, &set); err != 0)
      add_refusal(r, what + error_text(err) + "); running on any CPU");
  }
  return r;
}

ApplyResult apply_process_settings(const ProcessSettings& s) {
  ApplyResult r;
  if (s.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    add_refusal(r, "memory locking refused (mlockall: " + error_text(errno) + "); running with pageable memory");
  return r;
}

RtSettingsReporter::RtSettingsReporter(Sink sink) : sink_(std::move(sink)) {}

RtSettingsReporter::RtSettingsReporter(std::ostream& os)
    : sink_([&os](std::string_view line) { os << line << '\n' << std::flush; }) {}

void RtSettingsReporter::report(const ApplyResult& r) {
  if (r.ok) return;
  std::lock_guard lock(mutex_);
  if (refusals_++ == 0) sink_("carenav: " + r.message);
}

void RtSettingsReporter::print_summary() {
  std::lock_guard lock(mutex_);
  if (refusals_ <= 1 || summary_printed_) return;
  summary_printed_ = true;
  const std::uint64_t n = refusals_ - 1;
  sink_("carenav: " + std::to_string(n) + " more real-time setting refusal" + (n == 1 ? "" : "s") + " not shown");
}

std::uint64_t RtSettingsReporter::refusals() const {
  std::lock_guard lock(mutex_);
  return refusals_;
}

std::uint64_t RtSettingsReporter::suppressed() const {
  std::lock_guard lock(mutex_);
  return refusals_ == 0 ? 0 : refusals_ - 1;
}

}  // namespace carenav::rt
