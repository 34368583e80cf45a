// Simulated CiA 401 I/O module on any Channel (virtual bus or SocketCAN): boot-up, heartbeat,
// SDO server, PDOs (a co::Slave), plus the application: outputs looped back to inputs, a
// strobe-latched encoder, a script of timed input changes and faults.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "krcell/canopen/co/cia401.h"
#include "krcell/canopen/co/slave.h"

namespace krcell::canopen::sim {

struct EncoderConfig {
  bool enabled = false;
  unsigned strobe_output = 7;  ///< digital output bit (0-based) whose rising edge latches
  unsigned first_input = 8;    ///< first digital input bit (0-based) receiving the count
  unsigned bits = 16;          ///< width of the latched count
  double counts_per_second = 1000.0;
  /// false: the inputs change only at a latch (they always hold a latched value).
  /// true: a transparent latch - while the strobe is low the inputs follow the running count
  /// (updated every poll), a rising edge freezes them until the strobe falls. Reading them
  /// without the strobe protocol gives values that were never latched.
  bool transparent = false;
};

/// One scripted action, `at` relative to start().
struct ScriptStep {
  Duration at{0};
  enum class Op {
    input,
    analog,
    emcy,
    heartbeat,
    garbage,
    loopback,
    reboot,
    bus_error
  } op = Op::input;
  unsigned channel = 0;          ///< input bit / analog channel (0-based)
  int64_t value = 0;             ///< bit value, raw int16, EMCY code, on/off, frame count
  uint32_t error_classes = 0;    ///< bus_error: ErrorFrameInfo classes
  uint8_t error_controller = 0;  ///< bus_error: controller detail byte
  uint8_t error_register = 0x01;
};

/// Parse a script: one step per line, `<ms> <op> <args>`; `#` starts a comment.
///   100 in 3 1          digital input bit 3 (0-based) := 1
///   200 anin 0 16384    analog input 0 := 16384 (raw INTEGER16)
///   300 emcy 0x2310 1   EMCY error code 0x2310, error register 0x01
///   400 heartbeat off   stop heartbeats (on: resume)
///   500 garbage 50      send 50 malformed/unknown frames
///   600 loopback off    stop copying outputs to inputs (on: resume)
///   700 reboot          reset communication and send a boot-up message
///   800 buserror busoff an error frame as the CAN controller would report it, through the
///                       device's error injector (set_error_injector); kinds: busoff,
///                       passive, warning, active (back to error-active), restarted,
///                       protocol (a bus error that does not change the state), overflow
/// Throws std::runtime_error "<origin>:<line>: <problem>".
std::vector<ScriptStep> parse_script(const std::string& text, const std::string& origin);

struct DeviceConfig {
  uint8_t node_id = 1;
  cia401::Channels channels{8, 8, 2, 2};
  uint32_t vendor = 0x00000ABC, product = 0x00000401, revision = 0x00010000, serial = 1;
  bool loopback = true;  ///< digital outputs -> digital inputs, analog outputs -> analog inputs
  EncoderConfig encoder;
  std::vector<ScriptStep> script;
  uint32_t garbage_seed = 1;
};

/// Simulator control object, writable by SDO so that tests on a real bus can inject faults:
///   0x2F00:1 UNSIGNED16  suppress heartbeats for this many ms (0: resume now)
///   0x2F00:2 UNSIGNED16  send an EMCY with this error code (error register 0x01; 0: reset, 0x00)
///   0x2F00:3 UNSIGNED16  send this many malformed/unknown frames
constexpr uint16_t kControlObject = 0x2F00;

class Device {
 public:
  Device(Channel& ch, const Clock& clock, DeviceConfig cfg);

  void start();
  /// MUST be non-blocking.
  void poll();

  Slave& slave() noexcept { return slave_; }
  const DeviceConfig& config() const noexcept { return cfg_; }

  void set_input(unsigned bit, bool v);
  bool input(unsigned bit) const;
  bool output(unsigned bit) const;
  void set_analog_input(unsigned ch, int16_t raw);
  int16_t analog_output(unsigned ch) const;
  uint64_t latched_count() const noexcept { return latched_; }
  /// Called with every latched count (masked to the encoder width), e.g. to log them.
  void set_latch_handler(std::function<void(uint64_t)> f) { on_latch_ = std::move(f); }

  void send_garbage(unsigned frames);
  /// Where `buserror` script steps go: VirtualBus::inject_error on the virtual bus,
  /// SocketCanChannel::inject_error on vcan. Without one, bus_error steps are counted only.
  void set_error_injector(std::function<void(const CanFrame&)> f) { inject_ = std::move(f); }
  uint64_t bus_errors_sent() const noexcept { return bus_errors_sent_; }
  void set_loopback(bool on) noexcept { cfg_.loopback = on; }

 private:
  void on_outputs();
  void run_script(TimePoint now);
  uint32_t rnd() noexcept;

  Channel& ch_;
  const Clock& clock_;
  DeviceConfig cfg_;
  Slave slave_;
  TimePoint started_{0};
  std::size_t next_step_ = 0;
  bool last_strobe_ = false;
  uint64_t latched_ = 0;
  uint32_t rng_;
  Deadline heartbeat_pause_;
  std::function<void(const CanFrame&)> inject_;
  std::function<void(uint64_t)> on_latch_;
  void show_count(uint64_t count);
  uint64_t bus_errors_sent_ = 0;
};

}  // namespace krcell::canopen::sim
