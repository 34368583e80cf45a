// CANopen master (NMT master, SDO client, heartbeat and EMCY consumer, SYNC producer, PDOs).
//
// Threading: a Master is driven by exactly one thread (the plugin's bus thread, or the test).
// poll() reads every pending frame, runs the timers of the injected Clock and flushes the
// transmit queue; it MUST be and is non-blocking. Callbacks (events, SDO results) run inside
// poll() on that thread and MUST be non-blocking too.
//
// Boot sequence per node: NMT reset communication -> wait for the boot-up message (resent after
// boot_timeout) -> check identity 0x1018 (only the configured fields) -> configure by SDO
// (heartbeat producer time 0x1017, PDO communication and mapping parameters, the configured
// boot writes, in this order) -> NMT start -> operational, heartbeat consumer armed.
// A heartbeat timeout marks the node lost (event, its TPDO data invalid, its RPDOs no longer
// sent); a boot-up message from a lost or running node restarts the boot sequence.
// Bus-off (error frame): every node that is not waiting for its boot-up is marked lost at once
// (node_lost events), and nothing is transmitted while the controller is bus-off (queued frames
// are discarded, no SYNC, no PDO). When the controller is back (restarted / error-active), the
// heartbeats of the lost nodes come back and each gets an NMT reset communication, boots and is
// reconfigured: recovery is automatic.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "krcell/canopen/can/bus_state.h"
#include "krcell/canopen/co/object_dictionary.h"
#include "krcell/canopen/co/protocol.h"
#include "krcell/canopen/co/sdo_client.h"
#include "krcell/canopen/io/channel.h"
#include "krcell/canopen/util/clock.h"

namespace krcell::canopen {

struct PdoConfig {
  bool enabled = false;
  uint32_t cob_id = 0;  ///< 0: predefined connection set (0x180/0x200... + node-id)
  uint8_t transmission = transmission::event_profile;
  uint16_t inhibit_100us = 0;   ///< TPDO inhibit time, units of 100 us
  uint16_t event_timer_ms = 0;  ///< event timer, ms (TPDO: device side; RPDO: master resends)
  std::vector<PdoMapEntry> map;
  bool configure = true;  ///< write communication and mapping parameters by SDO at boot
};

struct SdoWrite {
  uint16_t index = 0;
  uint8_t subindex = 0;
  std::vector<uint8_t> data;  ///< little-endian
};

struct IdentityCheck {
  std::optional<uint32_t> vendor, product, revision, serial;  ///< 0x1018 sub 1..4
};

struct NodeConfig {
  uint8_t id = 0;  ///< 1..127
  std::string name;
  std::array<PdoConfig, 4> tpdo;  ///< device -> master
  std::array<PdoConfig, 4> rpdo;  ///< master -> device
  std::vector<SdoWrite> boot_writes;
  IdentityCheck identity;
  uint16_t heartbeat_ms = 100;        ///< producer time written to 0x1017; 0: not monitored
  uint16_t heartbeat_timeout_ms = 0;  ///< consumer timeout; 0: 1.5 x heartbeat_ms + 5 ms
  std::shared_ptr<const ObjectDictionary> eds;  ///< optional remote object dictionary
};

struct MasterConfig {
  Duration sync_period = std::chrono::milliseconds(4);  ///< 0: no SYNC producer
  Duration sdo_timeout = std::chrono::milliseconds(500);
  Duration boot_timeout = std::chrono::seconds(2);  ///< wait for boot-up before resending reset
  std::vector<NodeConfig> nodes;
};

/// Throws std::invalid_argument naming the node and field on a bad configuration (node-id
/// range, duplicates, COB-ID clashes, mapping longer than 64 bits, objects the EDS lacks or
/// cannot map).
void validate(const MasterConfig& cfg);

enum class NodeState : uint8_t {
  waiting_boot,  ///< reset sent, waiting for the boot-up message
  identifying,   ///< reading 0x1018
  configuring,   ///< SDO writes running
  operational,   ///< started, heartbeat monitored
  lost,          ///< heartbeat timed out; waiting for boot-up
  failed,        ///< identity mismatch or SDO abort during configuration; waiting for boot-up
  stopped,       ///< stopped by an NMT command from this master
};
const char* to_string(NodeState s) noexcept;

struct MasterEvent {
  enum class Kind : uint8_t {
    node_booted,       ///< boot-up message received
    node_operational,  ///< configured and started (recovered when it was lost before)
    node_lost,         ///< heartbeat timeout
    node_state,        ///< heartbeat reports an unexpected NMT state (text names it)
    config_error,      ///< identity mismatch or SDO error during the boot sequence (ec set)
    no_boot_up,        ///< no boot-up message within boot_timeout (reset resent)
    emcy,              ///< emergency message (emcy_code, error_register, mfr)
    bus_state,         ///< controller state change from an error frame
    bus_error,         ///< other error frame, channel error, RX overflow or TX drop
  };
  /// What a bus_error is about (bus_state events: error_frame).
  enum class BusError : uint8_t {
    none,
    error_frame,  ///< an error frame that did not change the controller state (bus problem)
    rx_overflow,  ///< frames lost before they were read (count = how many)
    tx_dropped,   ///< frames dropped because the transmit queue was full (count)
    channel,      ///< send or receive failed (ec set)
  };
  Kind kind;
  uint8_t node = 0;
  TimePoint time{0};
  std::error_code ec;
  uint16_t emcy_code = 0;
  uint8_t error_register = 0;
  std::array<uint8_t, 5> mfr{};
  BusState bus = BusState::active;  ///< bus_state: the new state
  BusError bus_error = BusError::none;
  uint64_t count = 0;  ///< rx_overflow / tx_dropped: frames lost
  std::string text;
};

struct MasterStats {
  uint64_t syncs_sent = 0;
  uint64_t syncs_late = 0;  ///< SYNC periods skipped because poll() came too late
  uint64_t tpdos_received = 0;
  uint64_t rpdos_sent = 0;
  uint64_t heartbeats = 0;
  uint64_t emcys = 0;
  uint64_t unknown_frames = 0;    ///< COB-ID not used by any configured node
  uint64_t malformed_frames = 0;  ///< known COB-ID, wrong length / RTR / extended
  uint64_t error_frames = 0;
  uint64_t bus_offs = 0;              ///< transitions into bus-off
  uint64_t tx_discarded_bus_off = 0;  ///< frames not sent because the controller was bus-off
};

class Master {
 public:
  /// Validates `cfg` (throws std::invalid_argument).
  Master(Channel& ch, const Clock& clock, MasterConfig cfg);

  /// Start the boot sequence of every node (NMT reset communication to all).
  void start();
  /// Receive, run timers, transmit. MUST be non-blocking.
  void poll();

  /// NMT command to one node or, with node 0, to all. Reset commands restart the boot sequence
  /// of the affected nodes; stop marks them stopped.
  void nmt(NmtCommand cmd, uint8_t node);

  /// Asynchronous SDO access to a configured node (results from poll()).
  /// `block`: SDO block transfer (falls back to segmented if the node refuses it).
  void sdo_read(uint8_t node, uint16_t index, uint8_t sub, SdoCallback cb, bool block = false);
  void sdo_write(uint8_t node, uint16_t index, uint8_t sub, std::vector<uint8_t> data,
                 SdoCallback cb, bool block = false);
  /// The SDO client of a configured node (block statistics, block size), or nullptr.
  SdoClient* sdo_client(uint8_t node) noexcept {
    Node* n = find(node);
    return n ? n->sdo.get() : nullptr;
  }

  /// Latest payload of TPDO `n` (0..3) of `node`. Returns false when the node is not
  /// operational or nothing was received since it became operational (inputs invalid).
  bool tpdo(uint8_t node, int n, std::array<uint8_t, 8>& data, TimePoint* received = nullptr,
            uint64_t* count = nullptr) const noexcept;
  /// Set the payload of RPDO `n` of `node`. Event-driven RPDOs go out at the next poll when the
  /// data changed (inhibit time respected); synchronous ones after the next SYNC.
  /// Real-time safe (no allocation). Returns false for an unknown node or disabled PDO.
  bool set_rpdo(uint8_t node, int n, const std::array<uint8_t, 8>& data) noexcept;

  NodeState node_state(uint8_t node) const noexcept;
  bool node_operational(uint8_t node) const noexcept {
    return node_state(node) == NodeState::operational;
  }
  BusState bus_state() const noexcept { return bus_; }
  const MasterStats& stats() const noexcept { return stats_; }
  const TxQueue& tx_queue() const noexcept { return tx_; }
  const MasterConfig& config() const noexcept { return cfg_; }

  void set_event_handler(std::function<void(const MasterEvent&)> h) { events_ = std::move(h); }
  /// Called from poll() for every accepted TPDO (node, PDO number). MUST be non-blocking.
  void set_tpdo_handler(std::function<void(uint8_t, int)> h) { on_tpdo_ = std::move(h); }

 private:
  struct Route {
    enum Kind : uint8_t { none, heartbeat, emcy, sdo, tpdo } kind = none;
    uint8_t node_index = 0;
    uint8_t pdo = 0;
  };
  struct Node {
    NodeConfig cfg;
    NodeState state = NodeState::waiting_boot;
    bool was_lost = false;
    bool start_confirmed = false;  // a heartbeat reported operational since the NMT start
    TimePoint start_time{0};
    std::unique_ptr<SdoClient> sdo;
    Deadline boot_deadline;
    Deadline heartbeat_deadline;
    Duration heartbeat_timeout{0};
    unsigned boot_generation = 0;   // invalidates SDO callbacks of an aborted boot sequence
    std::vector<SdoWrite> pending;  // configuration writes still to do
    std::size_t pending_pos = 0;
    std::array<std::array<uint8_t, 8>, 4> tpdo_data{};
    std::array<TimePoint, 4> tpdo_time{};
    std::array<uint64_t, 4> tpdo_count{};
    std::array<bool, 4> tpdo_valid{};
    std::array<uint8_t, 4> tpdo_len{};  // mapped length in bytes
    std::array<std::array<uint8_t, 8>, 4> rpdo_data{};
    std::array<std::array<uint8_t, 8>, 4> rpdo_sent{};
    std::array<bool, 4> rpdo_dirty{};
    std::array<bool, 4> rpdo_sent_once{};
    std::array<TimePoint, 4> rpdo_last_tx{};
    std::array<unsigned, 4> rpdo_sync_counter{};
    std::array<uint8_t, 4> rpdo_len{};
  };

  Node* find(uint8_t node) noexcept;
  const Node* find(uint8_t node) const noexcept;
  void emit(MasterEvent ev);
  void handle(const CanFrame& f, TimePoint now);
  void handle_heartbeat(Node& n, const CanFrame& f, TimePoint now);
  void begin_boot(Node& n, TimePoint now, bool send_reset);
  void on_boot_up(Node& n, TimePoint now);
  void identify(Node& n, TimePoint now);
  void configure(Node& n);
  void next_write(Node& n);
  void boot_failed(Node& n, const std::string& what, std::error_code ec);
  void go_operational(Node& n, TimePoint now);
  void mark_lost(Node& n, TimePoint now, const char* why = nullptr);
  void enter_bus_off(TimePoint now);
  void send_rpdo(Node& n, int p, TimePoint now);
  void run_sync(TimePoint now);
  void run_event_rpdos(TimePoint now);
  uint32_t tpdo_cob(const Node& n, int p) const noexcept;
  uint32_t rpdo_cob(const Node& n, int p) const noexcept;

  Channel& ch_;
  const Clock& clock_;
  MasterConfig cfg_;
  std::vector<Node> nodes_;
  std::array<int16_t, 128> node_index_{};  // node-id -> index into nodes_, -1 if none
  std::array<Route, 0x800> routes_{};
  TxQueue tx_;
  BusState bus_ = BusState::active;
  bool started_ = false;
  TimePoint next_sync_{0};
  uint64_t last_rx_overflow_ = 0;
  uint64_t last_tx_dropped_ = 0;
  MasterStats stats_;
  std::function<void(const MasterEvent&)> events_;
  std::function<void(uint8_t, int)> on_tpdo_;
};

}  // namespace krcell::canopen
