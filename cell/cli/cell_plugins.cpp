#include "cell_plugins.h"

#include <yaml-cpp/yaml.h>
#include <ostream>

namespace krcell::cli {

std::optional<CellPlugins> open_cell_plugins(const std::string& config_file, bool activate,
                                             std::ostream& err) {
  CellPlugins out;
  try {
    const YAML::Node root = YAML::LoadFile(config_file);
    if (const YAML::Node r = root["robot"]; r && r["model"])
      out.model = r["model"].as<std::string>();
  } catch (const YAML::Exception& e) {
    err << config_file << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": " << e.msg
        << "\n";
    return std::nullopt;
  }
  io::HostOptions hopt;
  hopt.plugin_dirs = io::default_plugin_dirs();
  out.host = std::make_unique<io::PluginHost>(hopt);
  try {
    out.config = io::load_cell_plugins(config_file, io::IoSize::k1024);
    out.host->load_or_throw(out.config);
    if (activate) out.host->activate_or_throw();
  } catch (const io::ConfigError& e) {
    for (const auto& d : e.diagnostics()) err << d.format() << "\n";
    return std::nullopt;
  } catch (const std::exception& e) {
    err << config_file << ": plugins: " << e.what() << "\n";
    return std::nullopt;
  }
  return out;
}

}  // namespace krcell::cli
