#pragma once
// The SCIP 2.0 laser on its own device thread (DESIGN §3): the controller runs
// `while (!stop) device.poll(50 ms)`. Each decoded scan is copied into the
// estimation's scan queue (no allocation: the slots are sized from
// make_prototype()) and the doorbell rings; the health and a state go out
// through a mailbox after every poll.
//
// Beam count: the controller's scan buffers are sized at start-up for
// expected_beams. A device whose start/end/cluster give another count is refused
// — at construction when the steps are configured, else at the first connection
// once the device's geometry is known — with an error naming the key; the device
// then stays in DeviceState::error and is never resized.
#include <cstdint>

#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"
#include "carenav/hal/device_health.hpp"
#include "carenav/hal/laser/scip_client.hpp"
#include "carenav/rt/devices/device_health_snapshot.hpp"
#include "carenav/rt/devices/sensors_config.hpp"
#include "carenav/rt/doorbell.hpp"
#include "carenav/rt/mailbox.hpp"
#include "carenav/rt/spsc_queue.hpp"

namespace carenav::rt {

using LaserScanQueue = SpscQueue<LaserScan, 8>;
using DeviceHealthMailbox = Mailbox<DeviceHealthSnapshot>;

class LaserDevice {
 public:
  /// A scan sized for cfg.expected_beams: the prototype of the scan queue. Not real-time safe.
  static LaserScan make_prototype(const LaserSourceConfig& cfg);

  /// Validates cfg (ConfigError naming the key, e.g. "laser.expected_beams") and
  /// preallocates; connects on the first poll(). Every time it reports (scan
  /// stamps, health times, snapshots) is CLOCK_MONOTONIC − time_origin, so the
  /// controller passes its t0 and gets controller time. `key_prefix` qualifies
  /// the keys in messages. Not real-time safe.
  LaserDevice(const LaserSourceConfig& cfg, LaserScanQueue& scans, Doorbell& doorbell, DeviceHealthMailbox& health,
              TimeNs time_origin = 0, const char* key_prefix = "laser");
  LaserDevice(const LaserDevice&) = delete;
  LaserDevice& operator=(const LaserDevice&) = delete;

  /// One step of the device thread: waits up to max_wait for data (returns after
  /// one scan or the timeout), pushes scans, updates and publishes the health.
  /// Does not allocate after start-up; makes system calls (device thread only).
  /// Once refused (state error) it only sleeps max_wait and republishes.
  void poll(TimeNs max_wait);

  /// Re-evaluates the state at `now` (CLOCK_MONOTONIC − time_origin) and
  /// publishes the snapshot; poll() does this after every step. Real-time safe.
  void publish(TimeNs now);

  /// A second reader of the snapshots (a Mailbox has one reader: e.g. the main
  /// thread's report and the planner each get their own). Call before the device
  /// thread starts. Not real-time safe.
  void also_publish_to(Mailbox<DeviceHealthSnapshot>& second) { second_ = &second; }

  DeviceState state() const { return state_; }
  const hal::DeviceHealth& health() const { return health_; }
  /// The scan period staleness is measured in: the device's once known, else nominal.
  TimeNs period() const;
  const hal::laser::ScipClient& client() const { return client_; }
  bool refused() const { return refused_; }

 private:
  struct Sink final : hal::laser::ScanSink {
    LaserDevice* self = nullptr;
    void on_scan(const LaserScan& scan) override;
  };
  void on_scan(const LaserScan& scan);
  void refuse(TimeNs now, int beams);
  void absorb_counters(TimeNs now);
  TimeNs now() const { return hal::laser::ScipClient::now() - origin_; }

  LaserSourceConfig cfg_;
  TimeNs origin_;
  const char* key_prefix_;
  hal::laser::ScipClient client_;
  LaserScanQueue& scans_;
  Doorbell& doorbell_;
  DeviceHealthMailbox& mailbox_;
  Mailbox<DeviceHealthSnapshot>* second_ = nullptr;
  Sink sink_;
  LaserScan scratch_;  ///< the scan restamped in controller time before the push
  hal::DeviceHealth health_;
  DeviceState state_ = DeviceState::connecting;
  bool refused_ = false;
  bool scan_in_poll_ = false;
  std::uint64_t checked_connects_ = 0;  ///< connections whose beam count was checked
  std::uint64_t seen_errors_ = 0;       ///< client error counters already counted
  std::uint64_t seen_losses_ = 0;       ///< client loss counters already counted
  std::uint64_t queue_drops_at_start_ = 0;
  std::array<char, 96> seen_error_text_{};
};

}  // namespace carenav::rt
