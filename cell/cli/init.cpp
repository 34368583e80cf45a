// krcell init DIR: a new cell — a robot root like KRC:\R1 (Program/, System/ with the shipped
// system modules, TP/, MADA/ with $MACHINE.DAT of the robot model) and a cell config
// DIR/cell.yaml on the sim plugin, ready for `krcell serve --config DIR/cell.yaml`.
#include <filesystem>
#include <iostream>
#include <string>

#include "commands.h"
#include "krl/system_modules.h"
#include "motion/robot_model.h"
#include "system/atomic_file.h"
#include "usage.h"
#include "vm/machine_data.h"
#include "vm/program_run.h"

namespace krcell::cli {

namespace {

constexpr const char* kProgram =
    "DEF MAIN( )\n"
    "  ;FOLD INI\n"
    "    BAS (#INITMOV,0 )\n"
    "  ;ENDFOLD (INI)\n"
    "  PTP {AXIS: A1 0,A2 -90,A3 90,A4 0,A5 30,A6 0}\n"
    "  PTP {AXIS: A1 30,A2 -80,A3 100,A4 0,A5 40,A6 0}\n"
    "  LIN {X 900,Y 300,Z 1200,A 180,B 40,C 180}\n"
    "  PTP {AXIS: A1 0,A2 -90,A3 90,A4 0,A5 30,A6 0}\n"
    "END\n";

std::string cell_yaml(const std::string& name, const std::string& model) {
  return "# Cell created by `krcell init`. Reference: docs/cli.md (krcell serve), "
         "docs/plugins.md,\n"
         "# docs/dds.md.\n"
         "cell: " +
         name +
         "\n"
         "robot:\n"
         "  name: R1\n"
         "  model: " +
         model +
         "\n"
         "  program: MAIN\n"
         "robot_dir: R1\n"
         "dds:\n"
         "  domain: 0\n"
         "  robot: R1\n"
         "plugins:\n"
         "  - name: sim\n"
         "    type: sim\n"
         "    owns:\n"
         "      in: [\"1-1024\"]\n"
         "      out: [\"1-1024\"]\n"
         "      anin: [\"1-32\"]\n"
         "      anout: [\"1-32\"]\n";
}

}  // namespace

int init_main(int argc, char** argv) {
  CLI::App app{
      "Creates a cell in DIR: DIR/cell.yaml and the robot root DIR/R1 (Program/MAIN.SRC,\n"
      "System/ with the shipped system modules, TP/, MADA/$MACHINE.DAT of the robot model).\n"
      "Refuses a DIR that is not empty.",
      "krcell init"};
  std::string dir;
  std::string model_name(motion::kDefaultRobotModel);
  std::string robots_dir = vm::default_robots_dir();
  app.add_option("dir", dir, "new cell directory")->required();
  app.add_option("--robot", model_name, "robot model (a configs/robots/*.yaml name)")
      ->capture_default_str();
  app.add_option("--robots-dir", robots_dir, "directory of the robot models")
      ->capture_default_str();
  if (int rc = parse_or_exit(app, argc, argv); rc >= 0) return rc;
  namespace fs = std::filesystem;
  motion::RobotModel model;
  try {
    model = motion::find_robot_model(robots_dir, model_name);
  } catch (const motion::RobotModelError& e) {
    std::cerr << "krcell init: " << e.what() << "\n";
    return 1;
  }
  const fs::path root(dir);
  std::error_code ec;
  if (fs::exists(root, ec) && !fs::is_empty(root, ec)) {
    std::cerr << "krcell init: " << dir << " exists and is not empty\n";
    return 1;
  }
  for (const char* sub : {"R1/Program", "R1/System", "R1/TP", "R1/MADA"}) {
    fs::create_directories(root / sub, ec);
    if (ec) {
      std::cerr << "krcell init: cannot create " << (root / sub).string() << ": " << ec.message()
                << "\n";
      return 1;
    }
  }
  auto write = [&](const fs::path& p, std::string_view text) {
    if (const std::error_code e = system::write_file_atomically(p, text)) {
      std::cerr << "krcell init: " << p.string() << ": " << e.message() << "\n";
      return false;
    }
    return true;
  };
  for (const krl::EmbeddedFile& f : krl::system_modules()) {
    if (!write(root / "R1/System" / std::string(f.name), f.text)) return 1;
  }
  if (!write(root / "R1/MADA/$MACHINE.DAT", vm::render_machine_dat(model))) return 1;
  if (!write(root / "R1/Program/MAIN.SRC", kProgram)) return 1;
  if (!write(root / "cell.yaml",
             cell_yaml(
                 root.filename().string().empty() ? std::string("cell") : root.filename().string(),
                 model.name))) {
    return 1;
  }
  std::cout << "krcell init: created " << (root / "cell.yaml").string() << " and "
            << (root / "R1").string() << "\nrun it: krcell serve --config "
            << (root / "cell.yaml").string() << " --start\n";
  return 0;
}

}  // namespace krcell::cli
