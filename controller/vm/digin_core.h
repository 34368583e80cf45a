// $DIGIN1..6 of the controller core (manual 5.6) when no digin plugin serves them: the machine
// data `SIGNAL $DIGINn $IN[a] TO $IN[b]`, `$DIGINnCODE`, `SIGNAL $STROBEn $OUT[s]` and
// `$STROBEnLEV` given as RunOptions::digin, and the strobe cycle on the I/O image.
//
// Strobe cycle of one channel (tick = IPO cycle, DESIGN.md step 2, after the inputs of step 1):
//   tick k:   a read is requested -> the strobe output goes to its active level ($STROBEnLEV);
//             the output image carries it to the device in step 6 (the device freezes its word)
//   tick k+1: all bits are read at once from $IN (the inputs of step 1), sign-interpreted as
//             $DIGINnCODE says, delivered (answering every request made before tick k's strobe)
//             and the strobe goes back to its inactive level.
// A channel without a strobe output is read in the tick of the request. DIGIN ON re-requests as
// soon as a word arrives, so a strobed channel delivers a new word every second cycle.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "motion/robot_model.h"
#include "vm/image.h"
#include "vm/interpreter.h"

namespace krcell::vm {

/// Machine data of one $DIGINn (manual 5.6): the robot model's `digin:` entry.
using DiginConfig = motion::RobotModel::Digin;
using DiginMachineData = std::array<DiginConfig, 6>;

/// Interprets `bits` raw bits (bit 0 = $IN[first_in]) as #SIGNED or #UNSIGNED.
std::int32_t digin_interpret(std::uint32_t raw, std::uint32_t bits, bool is_signed);

class CoreDigin final : public DiginSource {
 public:
  /// Checks the machine data against the I/O image: "" or the reason (channel, field). Bits
  /// 1..32, inputs within $IN[1..in_count], strobes within $OUT[1..out_count], no two strobes on
  /// the same output (manual 5.6: "strobe signals may NOT define the same output").
  static std::string validate(const DiginMachineData& md, std::uint32_t in_count,
                              std::uint32_t out_count);
  /// `outer`: the I/O plugins' source (asked first; null: none). Seeds $DIGINnCODE and
  /// $STROBEnLEV of the configured channels and puts the strobes to their inactive level.
  void configure(Interpreter& vm, const DiginMachineData& md, DiginSource* outer);
  bool digin_request(int ch, std::uint32_t& ticket) override;
  bool digin_poll(int ch, std::uint32_t ticket, std::int32_t& value, bool& valid) override;
  /// DESIGN.md step 2: runs the strobe cycle of the channels the core serves.
  void tick(Interpreter& vm);
  /// Strobe pulses raised so far on channel ch (1..6), for tests and the trace.
  std::uint32_t strobes(int ch) const { return ok(ch) ? ch_[ch - 1].strobes : 0; }

 private:
  struct Channel {
    DiginConfig cfg;
    bool latching = false;
    bool outer = false;  ///< the last request went to the plugins' source
    std::uint32_t requested = 0, served = 0, pending = 0, strobes = 0;
    std::int32_t value = 0;
    bool valid = false;
  };
  static bool ok(int ch) { return ch >= 1 && ch <= 6; }
  void sample(Interpreter& vm, Channel& c);
  void set_strobe(Interpreter& vm, const Channel& c, bool active);
  std::array<Channel, 6> ch_{};
  DiginSource* outer_ = nullptr;
  const StaticVar* in_ = nullptr;
  const StaticVar* out_ = nullptr;
  std::array<const StaticVar*, 6> code_{}, lev_{};
  std::uint32_t signed_ordinal_ = 1;
};

}  // namespace krcell::vm
