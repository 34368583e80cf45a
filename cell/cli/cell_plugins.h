// The I/O plugins of a cell config for `krcell run --config` and `krcell check --config`: load,
// configure and (for run) activate them, with the start-up errors printed as diagnostics.
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "io/cell_config.h"
#include "io/host.h"
#include "motion/robot_model.h"

namespace krcell::cli {

struct CellPlugins {
  std::unique_ptr<io::PluginHost> host;
  io::CellPluginConfig config;  ///< the `plugins:` section as loaded
  std::string model;            ///< robot.model of the config ("" if not given)
};

/// Loads the `plugins:` of `config_file` (activated when `activate`) for krcell run, check and
/// serve. Errors go to `err` as
/// "file:line:col: error NNNN: ..." lines; nullopt then.
std::optional<CellPlugins> open_cell_plugins(const std::string& config_file, bool activate,
                                             std::ostream& err);

}  // namespace krcell::cli
