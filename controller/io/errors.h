// Error/message numbers of the I/O subsystem (range 7100..7199). One table; docs/plugins.md
// lists them, the lead merges them into docs/errors.md.
#pragma once

#include <cstdint>

namespace krcell::io {

#define KRCELL_IO_ERRORS(X)                                                             \
  /* start-up: cell config `plugins:` section and plugin loading */                     \
  X(kConfigSyntax, 7100, "malformed plugins section")                                   \
  X(kConfigMissingKey, 7101, "required key missing")                                    \
  X(kConfigDuplicateName, 7102, "duplicate plugin instance name")                       \
  X(kConfigBadRange, 7103, "bad image range")                                           \
  X(kConfigOverlap, 7104, "overlapping ownership")                                      \
  X(kPluginNotFound, 7105, "plugin shared object not found")                            \
  X(kPluginLoadFailed, 7106, "plugin shared object could not be loaded")                \
  X(kPluginNoAbi, 7107, "plugin exports no ABI version")                                \
  X(kPluginAbiMismatch, 7108, "plugin ABI version mismatch")                            \
  X(kPluginNoFactory, 7109, "plugin factory missing or failed")                         \
  X(kPluginBadParam, 7110, "bad plugin parameter")                                      \
  X(kPluginActivateFailed, 7111, "plugin activation failed")                            \
  X(kConfigUnknownKey, 7112, "unknown key")                                             \
  X(kConfigConstantInput, 7113, "$IN[1025]/$IN[1026] are constant and cannot be owned") \
  /* run time: messages posted to the message window */                                 \
  X(kOwnershipViolation, 7150, "plugin wrote outside its owned ranges")                 \
  X(kDeviceLost, 7151, "device lost")                                                   \
  X(kPluginFault, 7152, "plugin fault: inputs invalid, outputs in safe state")          \
  X(kPluginRecovered, 7153, "plugin recovered")                                         \
  X(kDeviceRecovered, 7154, "device recovered")                                         \
  X(kDeviceEmergency, 7155, "device emergency")                                         \
  X(kAnalogStale, 7156, "analog input stale")                                           \
  X(kMessagesDropped, 7157, "I/O messages dropped (queue full)")                        \
  X(kAnalogClamped, 7158, "analog value clamped to range")                              \
  X(kDiginTimeout, 7159, "DIGIN input bits invalid")                                    \
  /* run time: fieldbus (CAN) controller and node management */                         \
  X(kBusOff, 7160, "CAN bus-off: no communication, all nodes lost")                     \
  X(kBusErrorPassive, 7161, "CAN controller error-passive or error-warning")            \
  X(kBusActive, 7162, "CAN controller error-active again")                              \
  X(kBusFramesLost, 7163, "CAN frames lost (receive overflow or transmit queue full)")  \
  X(kBusChannelError, 7164, "CAN channel error (send or receive failed)")               \
  X(kBusProblem, 7165, "CAN bus problem reported by the controller")                    \
  X(kDeviceNoBootUp, 7166, "device sends no boot-up message")                           \
  X(kDeviceUnexpectedState, 7167, "device in an unexpected NMT state")                  \
  X(kDeviceConfigFailed, 7168, "device configuration failed (identity or SDO abort)")

enum class IoError : std::uint16_t {
#define KRCELL_IO_ENUM(name, num, text) name = num,
  KRCELL_IO_ERRORS(KRCELL_IO_ENUM)
#undef KRCELL_IO_ENUM
};

/// Short text of an error number ("" if unknown).
const char* io_error_text(IoError e) noexcept;
constexpr std::uint16_t number(IoError e) noexcept {
  return static_cast<std::uint16_t>(e);
}

}  // namespace krcell::io
