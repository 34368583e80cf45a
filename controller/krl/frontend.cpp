#include "krl/frontend.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <system_error>

#include "krl/ast.h"
#include "krl/linker.h"
#include "krl/parser.h"
#include "krl/program.h"
#include "krl/system_modules.h"

namespace krcell::krl {

namespace fs = std::filesystem;

CheckResult::CheckResult() = default;
CheckResult::~CheckResult() = default;

std::vector<Diagnostic> CheckResult::user_diagnostics() const {
  std::vector<Diagnostic> out;
  for (const Diagnostic& d : diags.sorted()) {
    if (d.loc.file < sources.size() && sources.file(d.loc.file).system) continue;
    out.push_back(d);
  }
  return out;
}

std::size_t CheckResult::user_error_count() const {
  std::size_t n = 0;
  for (const Diagnostic& d : diags.all()) {
    if (d.severity != Severity::Error) continue;
    if (d.loc.file < sources.size() && sources.file(d.loc.file).system) continue;
    ++n;
  }
  return n;
}

std::vector<std::string> collect_krl_files(const std::vector<std::string>& paths,
                                           std::vector<std::string>* missing) {
  std::vector<std::string> out;
  for (const std::string& p : paths) {
    std::error_code ec;
    const fs::file_status st = fs::status(p, ec);
    if (ec || !fs::exists(st)) {
      if (missing) missing->push_back(p);
      continue;
    }
    if (fs::is_directory(st)) {
      std::vector<std::string> found;
      for (auto it = fs::recursive_directory_iterator(
               p, fs::directory_options::skip_permission_denied, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (!it->is_regular_file(ec)) continue;
        const std::string path = it->path().string();
        if (file_kind_of(path) != FileKind::Other) found.push_back(path);
      }
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else {
      out.push_back(p);
    }
  }
  return out;
}

namespace {

// Modules the user may replace with their own (a backup's KRC/R1/System has its own BAS.SRC,
// $CONFIG.DAT ...). $OPERATE.DAT holds the system's types and is always the shipped one.
bool replaceable(std::string_view module) {
  return module != "$OPERATE";
}

void add_system_modules(CheckResult& r) {
  std::set<std::string> user_modules;
  for (const auto& f : r.sources.files()) user_modules.insert(f->module_name());
  for (const EmbeddedFile& e : system_modules()) {
    if (file_kind_of(e.name) == FileKind::Other) continue;
    std::string path = "<system>/";
    path += e.name;
    SourceFile probe;
    probe.path = path;
    const std::string module = probe.module_name();
    if (replaceable(module) && user_modules.count(module)) continue;
    r.sources.add(path, std::string(e.text), /*system=*/true);
  }
}

void parse_and_check(CheckResult& r, std::size_t first_file, const CheckOptions& options) {
  if (options.system_modules) add_system_modules(r);
  for (std::size_t i = first_file; i < r.sources.size(); ++i) {
    const SourceFile& f = r.sources.file(static_cast<std::uint32_t>(i));
    if (f.kind == FileKind::Other) {
      r.diags.report(Err::FileKindUnknown, SourceLoc{f.id, 0, 0});
      continue;
    }
    if (f.text.empty() && f.line_count() <= 1) {
      // An unreadable file was registered with empty text and already reported.
      bool unreadable = false;
      for (const Diagnostic& d : r.diags.all()) {
        if (d.loc.file == f.id && d.code == Err::FileUnreadable) unreadable = true;
      }
      if (unreadable) continue;
    }
    if (auto m = parse_module(f, r.diags)) r.modules.push_back(std::move(m));
  }
  if (!options.semantic) return;
  std::vector<const ast::Module*> mods;
  mods.reserve(r.modules.size());
  for (const auto& m : r.modules) mods.push_back(m.get());
  r.host_prototypes.clear();
  for (const std::string& h : options.host_prototypes)
    r.host_prototypes.push_back(to_upper_ascii(h));
  r.program = link_and_check(mods, r.sources, r.diags, r.host_prototypes);
}

}  // namespace

std::unique_ptr<CheckResult> check_paths(const std::vector<std::string>& paths,
                                         const CheckOptions& options) {
  auto r = std::make_unique<CheckResult>();
  std::vector<std::string> missing;
  const std::vector<std::string> files = collect_krl_files(paths, &missing);
  for (const std::string& m : missing) {
    const SourceFile* f = r->sources.add(m, {});
    r->diags.report(Err::FileUnreadable, SourceLoc{f->id, 0, 0}, "no such file or directory");
  }
  const std::size_t first = r->sources.size();
  for (const std::string& p : files) r->sources.load(p, r->diags);
  parse_and_check(*r, first, options);
  return r;
}

std::unique_ptr<CheckResult> check_texts(
    const std::vector<std::pair<std::string, std::string>>& files, const CheckOptions& options) {
  auto r = std::make_unique<CheckResult>();
  for (const auto& [path, text] : files) r->sources.add(path, text);
  parse_and_check(*r, 0, options);
  return r;
}

std::string format_diagnostic(const SourceManager& sources, const Diagnostic& d) {
  std::string s = d.loc.file < sources.size() ? sources.file(d.loc.file).path : "<unknown>";
  if (d.loc.line != 0) {
    s += ':' + std::to_string(d.loc.line) + ':' + std::to_string(d.loc.col);
  }
  s += d.severity == Severity::Error ? ": error " : ": warning ";
  s += std::to_string(d.number());
  s += ": ";
  s += d.message();
  return s;
}

}  // namespace krcell::krl
