// The front-end driver: finds KRL files, loads and parses them with the shipped system modules,
// links and checks the program. Used by `krcell check`, the conformance runner and the runtime.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "krl/diagnostics.h"
#include "krl/source.h"

namespace krcell::krl {

namespace ast {
struct Module;
}
struct Program;

struct CheckOptions {
  /// Load the system modules shipped in controller/krl-system ($OPERATE.DAT always; BAS.SRC,
  /// $CONFIG.DAT, IR_STOPM.SRC ... unless the user's files contain a module of the same name).
  bool system_modules = true;
  /// Run the linker and checker (false: lex and parse only).
  bool semantic = true;
  /// Functions provided by the host or plugins ("EXTFCT INT VISION_CALIB_BASE(INT:IN)").
  std::vector<std::string> host_prototypes;
};

struct CheckResult {
  SourceManager sources;
  DiagnosticSink diags;
  std::vector<std::unique_ptr<ast::Module>> modules;  ///< user modules first, then system ones
  std::unique_ptr<Program> program;                   ///< null when semantic checking was off
  std::vector<std::string> host_prototypes;           ///< CheckOptions' (the Program refers to)

  CheckResult();
  ~CheckResult();
  CheckResult(const CheckResult&) = delete;
  CheckResult& operator=(const CheckResult&) = delete;

  /// Diagnostics in files given by the user (not in shipped system modules), sorted.
  std::vector<Diagnostic> user_diagnostics() const;
  std::size_t user_error_count() const;
};

/// Expands directories recursively into their .SRC/.DAT/.SUB files (any case), sorted by path.
/// Plain files are taken as given. Paths that do not exist are reported as FileUnreadable.
std::vector<std::string> collect_krl_files(const std::vector<std::string>& paths,
                                           std::vector<std::string>* missing = nullptr);

/// Checks a set of files or directories as one program (a backup's KRC tree, a module, ...).
std::unique_ptr<CheckResult> check_paths(const std::vector<std::string>& paths,
                                         const CheckOptions& options = {});

/// Checks in-memory files (path, text) — for tests and the fuzzer.
std::unique_ptr<CheckResult> check_texts(
    const std::vector<std::pair<std::string, std::string>>& files,
    const CheckOptions& options = {});

/// "file:line:col: error NNNN: message" (editors parse this form).
std::string format_diagnostic(const SourceManager& sources, const Diagnostic& d);

}  // namespace krcell::krl
