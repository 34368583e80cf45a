// krcell check: the controller's compiler and linker, offline.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cell_plugins.h"
#include "commands.h"
#include "krl/frontend.h"
#include "system/atomic_file.h"
#include "system/json.h"
#include "usage.h"
#include "vm/host_functions.h"

namespace krcell::cli {
namespace {

namespace fs = std::filesystem;
using krl::Diagnostic;
using krl::Severity;

void print_json(const krl::CheckResult& r, const std::vector<Diagnostic>& diags,
                std::size_t user_files) {
  system::JsonWriter w(true);
  std::size_t errors = 0, warnings = 0;
  for (const Diagnostic& d : diags) (d.severity == Severity::Error ? errors : warnings)++;
  w.begin_object();
  w.key("files").value(static_cast<unsigned long>(user_files));
  w.key("errors").value(static_cast<unsigned long>(errors));
  w.key("warnings").value(static_cast<unsigned long>(warnings));
  w.key("diagnostics").begin_array();
  for (const Diagnostic& d : diags) {
    w.begin_object();
    w.key("file").value(r.sources.file(d.loc.file).path);
    w.key("line").value(d.loc.line);
    w.key("column").value(d.loc.col);
    w.key("severity").value(d.severity == Severity::Error ? "error" : "warning");
    w.key("number").value(d.number());
    w.key("message").value(d.message());
    if (!d.notes.empty()) {
      w.key("notes").begin_array();
      for (const auto& n : d.notes) {
        w.begin_object();
        w.key("file").value(n.loc.file < r.sources.size() ? r.sources.file(n.loc.file).path : "");
        w.key("line").value(n.loc.line);
        w.key("column").value(n.loc.col);
        w.key("text").value(n.text);
        w.end_object();
      }
      w.end_array();
    }
    w.end_object();
  }
  w.end_array();
  w.end_object();
  std::cout << w.str() << "\n";
}

constexpr std::string_view kErrHeader = "Line\tCol.\tError No.\tDescription";

/// NAME.ERR beside each faulty module in the controller's table form; removes an .ERR written by
/// an earlier check of a module that is now clean.
int write_err_files(const krl::CheckResult& r, const std::vector<Diagnostic>& diags) {
  // module path (directory + stem) -> rows per source file, in file order
  std::map<fs::path, std::map<std::string, std::vector<const Diagnostic*>>> by_module;
  std::set<fs::path> checked;
  for (const auto& f : r.sources.files()) {
    if (f->system || f->kind == krl::FileKind::Other) continue;
    fs::path p(f->path);
    checked.insert(p.parent_path() / p.stem());
  }
  for (const Diagnostic& d : diags) {
    if (d.severity != Severity::Error) continue;
    const auto& f = r.sources.file(d.loc.file);
    fs::path p(f.path);
    by_module[p.parent_path() / p.stem()][p.filename().string()].push_back(&d);
  }
  int failures = 0;
  for (const fs::path& m : checked) {
    const fs::path err = m.string() + ".ERR";
    auto it = by_module.find(m);
    if (it == by_module.end()) {
      std::ifstream in(err);
      std::string first;
      if (in && std::getline(in, first) && first.rfind("File", 0) == 0) {
        std::error_code ec;
        fs::remove(err, ec);
      }
      continue;
    }
    std::string text;
    for (const auto& [file, rows] : it->second) {
      if (!text.empty()) text += "\n";
      text += "File\t" + file + "\n";
      text += kErrHeader;
      text += "\n";
      for (const Diagnostic* d : rows) {
        text += std::to_string(d->loc.line) + "\t" + std::to_string(d->loc.col) + "\t" +
                std::to_string(d->number()) + "\t" + d->message() + "\n";
        const auto line = r.sources.file(d->loc.file).line_text(d->loc.line);
        text += "\t\t\t";
        text.append(line.substr(0, 200));
        text += "\n";
      }
    }
    std::string error;
    if (system::write_file_atomically(err, text, &error)) {
      std::cerr << "krcell check: " << error << "\n";
      ++failures;
    }
  }
  return failures;
}

}  // namespace

int check_main(int argc, char** argv) {
  CLI::App app{
      "Checks KRL files (.SRC, .DAT, .SUB) as the controller's compiler and linker would.\n"
      "Files and directories given together form one program (e.g. a backup's KRC/R1 and\n"
      "KRC/STEU trees). Prints file:line:col: error NNNN: message.\n"
      "Exit codes: 0 clean (warnings allowed), 1 errors found, 2 usage error.",
      "krcell check"};
  std::vector<std::string> paths;
  std::string format = "text";
  bool err_files = false, no_system = false, no_warnings = false, syntax_only = false;
  app.add_option("paths", paths, "files or directories")->required();
  app.add_option("--format", format, "output format: text or json")
      ->check(CLI::IsMember({"text", "json"}));
  app.add_flag("--err-files", err_files,
               "write NAME.ERR beside each faulty module (the controller's error list)");
  app.add_flag("--no-system", no_system, "do not load the shipped system modules");
  app.add_flag("--syntax-only", syntax_only, "lex and parse only");
  app.add_flag("-w,--no-warnings", no_warnings, "do not print warnings");
  std::string config;
  app.add_option("--config", config,
                 "cell config: also know the KRL functions its plugins offer (VISION_CALIB_BASE)")
      ->check(CLI::ExistingFile);
  if (int rc = parse_or_exit(app, argc, argv); rc >= 0) return rc;

  krl::CheckOptions opt;
  opt.system_modules = !no_system;
  opt.semantic = !syntax_only;
  if (!config.empty()) {
    // Configured, not activated: only their function prototypes are needed.
    auto plugins = open_cell_plugins(config, false, std::cerr);
    if (!plugins) return 1;
    opt.host_prototypes = vm::host_prototypes(plugins->host->krl_functions());
    plugins->host->shutdown();
  }
  const auto result = krl::check_paths(paths, opt);
  std::vector<Diagnostic> diags = result->user_diagnostics();
  if (no_warnings)
    std::erase_if(diags, [](const Diagnostic& d) { return d.severity != Severity::Error; });
  std::size_t user_files = 0;
  for (const auto& f : result->sources.files()) user_files += f->system ? 0 : 1;

  if (format == "json") {
    print_json(*result, diags, user_files);
  } else {
    for (const Diagnostic& d : diags) {
      std::cout << krl::format_diagnostic(result->sources, d) << "\n";
      for (const auto& n : d.notes) {
        std::cout << "  "
                  << (n.loc.file < result->sources.size() ? result->sources.file(n.loc.file).path
                                                          : "")
                  << ":" << n.loc.line << ":" << n.loc.col << ": note: " << n.text << "\n";
      }
    }
    std::size_t errors = 0;
    for (const Diagnostic& d : diags) errors += d.severity == Severity::Error ? 1 : 0;
    std::cerr << user_files << (user_files == 1 ? " file" : " files") << " checked, " << errors
              << (errors == 1 ? " error" : " errors") << "\n";
  }
  if (err_files && write_err_files(*result, diags) != 0) return 1;
  return result->user_error_count() > 0 ? 1 : 0;
}

}  // namespace krcell::cli
