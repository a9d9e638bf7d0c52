#pragma once
// Real-time settings (DESIGN §3): requested, and when refused (no privilege,
// bad priority, absent CPU) the program says so once and runs on.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "carenav/core/validation.hpp"

namespace carenav::rt {

struct ThreadSettings {
  std::string name;       ///< thread name (at most 15 characters, Linux limit); empty: keep
  int priority = 0;       ///< 0 → SCHED_OTHER, 1..99 → SCHED_FIFO at that priority
  std::vector<int> cpus;  ///< CPU affinity; empty → no affinity (any CPU)
  void validate(Validator& v) const;
};

struct ProcessSettings {
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE): no page faults in the loop
  void validate(Validator& v) const;
};

/// ok is false if anything was refused; message then lists each refusal and what
/// the program does instead ("...; running with normal scheduling"), joined by "; ".
struct ApplyResult {
  bool ok = true;
  std::string message;
};

/// Applies settings to the calling thread: pthread_setname_np (name cut to 15
/// characters), pthread_setschedparam, pthread_setaffinity_np. Never throws
/// on a refusal. Not real-time safe (call at thread start).
ApplyResult apply_thread_settings(const ThreadSettings& s);
/// Applies process-wide settings (mlockall). Not real-time safe.
ApplyResult apply_process_settings(const ProcessSettings& s);

/// Says the first refusal once, in one line prefixed "carenav: ", and counts the
/// rest, so a machine without real-time privilege gets one clear message rather
/// than one per thread. Thread-safe (threads apply their settings concurrently at
/// start-up). Not real-time safe.
class RtSettingsReporter {
 public:
  using Sink = std::function<void(std::string_view)>;
  explicit RtSettingsReporter(Sink sink);
  explicit RtSettingsReporter(std::ostream& os);  ///< writes each line plus '\n'

  /// Reports r if it is a refusal: the first is printed, later ones counted.
  void report(const ApplyResult& r);
  /// If refusals were held back, prints "carenav: N more real-time setting refusal(s) not shown".
  void print_summary();
  std::uint64_t refusals() const;   ///< refused results seen, printed or not
  std::uint64_t suppressed() const;  ///< refusals not printed

 private:
  Sink sink_;
  mutable std::mutex mutex_;
  std::uint64_t refusals_ = 0;
  bool summary_printed_ = false;
};

}  // namespace carenav::rt
