// The linker and semantic checker of the KRL front end: the entry point.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "krl/diagnostics.h"
#include "krl/source.h"

namespace krcell::krl {

namespace ast {
struct Module;
}
struct Program;

/// Links the parsed modules into one program and checks it as the controller's compiler and
/// linker do (docs/krl-checks.md lists every check with its error number).
///
/// `modules` are all files of the program, user and system ones (SourceFile::system), in any
/// order; a .SRC/.SUB and the .DAT of the same module name form one module. Diagnostics go to
/// `diags` (the sink keeps one error per line). Always returns a Program, also after errors:
/// erroneous expressions have the Error type. The modules are annotated in place (sema_type /
/// sema_symbol slots, see program.h) and must outlive the Program.
///
/// `host_prototypes` ("EXTFCT INT VISION_CALIB_BASE(INT:IN)") declare functions the host or a
/// plugin provides at run time (vm/host_functions.h); they must outlive the Program.
std::unique_ptr<Program> link_and_check(std::span<const ast::Module* const> modules,
                                        const SourceManager& sources, DiagnosticSink& diags,
                                        std::span<const std::string> host_prototypes = {});

}  // namespace krcell::krl
