#pragma once
// The hub of the userspace virtual CAN bus: every frame a node sends goes to every
// OTHER node (vcan semantics; to the sender too only if it asked for
// recv_own_msgs), through each node's filters and error mask, with fault injection
// for tests (drop probability, fixed delay, error frames, bus-off).
//
// Two ways to run it:
//  - deterministic: nodes from connect_inprocess() (socketpairs), the owner calls
//    pump(now) from one thread; nodes are served in slot order, so the same sends
//    and pump times give the same deliveries. Delays are measured in `now`.
//  - threaded: start(path) serves a listening Unix SOCK_SEQPACKET socket from its
//    own thread on CLOCK_MONOTONIC; VirtualBusTransport::connect(path) and
//    VirtualBusControl talk to it. stop() joins the thread and removes the socket.
// Ordering: each connection's packets are handled in the order sent. Across
// connections the hub reads slot by slot (pump: everything pending per node;
// threaded: up to 64 packets per node per wake-up), so a frame from node A and a
// command from a control client sent right after it may be handled either way.
// The wire format is in virtual_bus_wire.hpp.
#include <atomic>
#include <array>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/can/virtual_bus_stats.hpp"
#include "carenav/hal/can/virtual_bus_transport.hpp"
#include "carenav/hal/can/virtual_bus_wire.hpp"

namespace carenav::hal::can {

struct VirtualBusConfig {
  int max_nodes = 16;                ///< node and control connections at once
  int delay_queue_capacity = 4096;   ///< frames held by the delay fault; more are lost (counted)
  double drop_probability = 0.0;     ///< [0, 1], chance that a sent frame reaches nobody
  TimeNs delay = 0;                  ///< ns, >= 0, fixed transit delay
  std::uint64_t seed = 1;            ///< drop decisions (carenav::Rng)

  void validate(Validator& v) const;
};

class VirtualBusHub {
 public:
  /// Preallocates the node slots and the delay queue. Throws ConfigError when the
  /// configuration is invalid. Not real-time safe.
  explicit VirtualBusHub(const VirtualBusConfig& config = {});
  ~VirtualBusHub();  ///< stops the thread if running, closes every node
  VirtualBusHub(const VirtualBusHub&) = delete;
  VirtualBusHub& operator=(const VirtualBusHub&) = delete;

  /// A node connected through a socketpair, registered in the lowest free slot.
  /// Deterministic mode only (throws std::logic_error while the thread runs; throws
  /// ConfigError when every slot is taken). Not real-time safe.
  std::unique_ptr<VirtualBusTransport> connect_inprocess(const std::string& name,
                                                         bool recv_own_msgs = false);
  /// Registers an already connected SOCK_SEQPACKET descriptor (taking ownership)
  /// whose peer will start with Hello, as a listener-accepted connection does.
  /// Deterministic mode only; returns false (and closes fd) when no slot is free.
  bool adopt_connection(int fd);

  /// Reads every pending packet of every node (slot order, one pass: the nodes
  /// must be driven by the calling thread), then delivers the frames whose delay
  /// has elapsed at `now`. Deterministic mode only. Real-time safe except for
  /// stats queries from control clients.
  void pump(TimeNs now);

  /// Serves `socket_path` from a new thread. Removes a stale socket file nobody
  /// listens on; throws ConfigError when the path is in use or cannot be bound.
  void start(const std::string& socket_path);
  /// Stops the thread, closes every connection and removes the socket file.
  void stop();
  [[nodiscard]] bool running() const { return running_.load(std::memory_order_acquire); }

  // Fault injection by the owner in deterministic mode (a running threaded hub takes
  // them from VirtualBusControl). Not real-time safe.
  void set_drop_probability(double p);  ///< clamped to [0, 1]
  void set_delay(TimeNs delay);         ///< negative means 0
  /// Sends CAN_ERR_FLAG | classes with `data` to every node whose error mask has one
  /// of the classes.
  void inject_error_frame(can_err_mask_t classes, const std::array<std::uint8_t, 8>& data, TimeNs now);
  /// Bus-off: pending frames are lost, every node gets a CAN_ERR_BUSOFF error frame
  /// (if its error mask asks) and a bus-state announcement; sends are refused.
  void set_bus_off(TimeNs now);
  /// Leaves bus-off: nodes get CAN_ERR_RESTARTED (if asked) and the announcement.
  void recover(TimeNs now);
  [[nodiscard]] bool bus_off() const { return bus_off_; }

  /// Counters. While the thread runs, ask VirtualBusControl instead (these read the
  /// hub thread's state without synchronisation). Not real-time safe.
  [[nodiscard]] HubStats stats() const;
  /// One entry per used slot, in slot order: its current connection, or the last
  /// one if it is free now (a reused slot starts from zero).
  [[nodiscard]] std::vector<HubNodeStats> node_stats() const;

 private:
  struct Node {
    int fd = -1;
    bool handshaken = false;
    bool control = false;
    bool recv_own = false;
    std::vector<can_filter> filters;  // capacity wire::kMaxFilters
    std::size_t filter_count = 0;
    can_err_mask_t err_mask = 0;
    HubNodeStats stats;
  };
  struct Pending {
    can_frame frame{};
    int sender = -1;
    TimeNs due = 0;
  };

  int free_slot() const;
  void open_slot(int slot, int fd, bool handshaken);
  void close_slot(int slot);
  /// Reads up to `limit` packets from one node; returns how many were read.
  int read_node(int slot, TimeNs now, int limit);
  void handle_packet(int slot, std::span<const std::uint8_t> message, TimeNs now);
  void handle_command(int slot, const wire::Command& c, TimeNs now);
  void accept_frame(int slot, const can_frame& f, TimeNs now);
  void deliver(const can_frame& f, int sender, TimeNs now);
  void deliver_due(TimeNs now);
  void broadcast_bus_state();
  void send_error_frame(can_err_mask_t classes, const std::array<std::uint8_t, 8>& data, TimeNs now);
  bool send_to(int slot, std::span<const std::uint8_t> packet);
  void thread_main();

  VirtualBusConfig config_;
  Rng rng_;
  std::vector<Node> nodes_;
  std::vector<Pending> queue_;  // ring buffer
  std::size_t queue_head_ = 0;
  std::size_t queue_size_ = 0;
  bool bus_off_ = false;
  HubStats stats_;
  std::array<std::uint8_t, wire::kMaxPacket> rx_buf_{};
  std::array<std::uint8_t, wire::kMaxPacket> tx_buf_{};

  std::string socket_path_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace carenav::hal::can
