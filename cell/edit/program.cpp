#include "edit/program.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "krl/parser.h"

namespace krcell::edit {

namespace ast = krl::ast;

std::size_t LoadedFile::offset_of(const krl::SourceLoc& loc) const {
  if (!loc.valid()) return 0;
  return bom + file->line_starts.at(loc.line - 1) + loc.col - 1;
}

Where LoadedFile::where(std::size_t offset) const {
  return Where{path, lines->line_of(offset), lines->col_of(offset)};
}

std::span<const krl::Token> LoadedFile::tokens_on(std::uint32_t first, std::uint32_t last) const {
  auto b = std::lower_bound(tokens.begin(), tokens.end(), first,
                            [](const krl::Token& t, std::uint32_t l) { return t.line < l; });
  auto e = std::upper_bound(b, tokens.end(), last,
                            [](std::uint32_t l, const krl::Token& t) { return l < t.line; });
  return {&*tokens.begin() + (b - tokens.begin()), static_cast<std::size_t>(e - b)};
}

std::unique_ptr<LoadedFile> parse_text(const std::string& path, std::string raw) {
  auto f = std::make_unique<LoadedFile>();
  f->path = path;
  f->raw = std::move(raw);
  f->bom = f->raw.size() >= 3 && f->raw.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  f->sources = std::make_unique<krl::SourceManager>();
  f->file = f->sources->add(path, f->raw);
  f->module = krl::parse_module(*f->file, f->diags);
  krl::DiagnosticSink lex_diags;
  f->tokens = krl::lex(*f->file, lex_diags).tokens;
  f->lines = std::make_unique<LineIndex>(f->raw);
  return f;
}

std::unique_ptr<LoadedFile> load_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw EditError(Errc::FileUnreadable, Where{path}, "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw EditError(Errc::FileUnreadable, Where{path}, "cannot open");
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw EditError(Errc::FileUnreadable, Where{path}, "read error");
  return parse_text(path, std::move(raw));
}

std::string find_dat_for(const std::string& src_path) {
  namespace fs = std::filesystem;
  const fs::path p(src_path);
  const std::string stem = krl::to_upper_ascii(p.stem().string());
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path q = it->path();
    if (krl::to_upper_ascii(q.stem().string()) == stem &&
        krl::to_upper_ascii(q.extension().string()) == ".DAT")
      return (p.has_parent_path() ? q : q.filename()).string();
  }
  return {};
}

std::unique_ptr<Program> Program::load(const std::string& src_path, bool require_dat) {
  std::unique_ptr<Program> p(new Program());
  p->files_[0] = load_file(src_path);
  const std::string dat = find_dat_for(src_path);
  if (dat.empty()) {
    if (require_dat) throw EditError(Errc::DatMissing, Where{src_path}, "");
  } else {
    p->files_[1] = load_file(dat);
  }
  p->index();
  return p;
}

std::unique_ptr<Program> Program::from_texts(const std::string& src_path, std::string src,
                                             const std::string& dat_path, std::string dat) {
  std::unique_ptr<Program> p(new Program());
  p->files_[0] = parse_text(src_path, std::move(src));
  if (!dat_path.empty()) p->files_[1] = parse_text(dat_path, std::move(dat));
  p->index();
  return p;
}

void Program::index() {
  if (has_dat()) index_dat();
  index_src();
}

void Program::index_dat() {
  const LoadedFile& f = dat();
  if (!f.module->data) return;
  // Count declarations per line so a line holding several can be told apart.
  std::map<std::uint32_t, int> per_line;
  for (const ast::Decl* d : f.module->data->decls) {
    if (const auto* vd = ast::dyn_cast<ast::VarDecl>(d)) {
      per_line[vd->loc.line] += static_cast<int>(vd->names.size());
    } else {
      per_line[d->loc.line] += 1;
    }
  }
  for (const ast::Decl* d : f.module->data->decls) {
    const auto* vd = ast::dyn_cast<ast::VarDecl>(d);
    if (!vd) continue;
    for (const ast::DeclaredName& dn : vd->names) {
      DatDecl dd;
      dd.name = std::string(dn.name.upper);
      dd.type = std::string(vd->type.name.upper);
      dd.base = vd->type.base;
      dd.line = dn.name.loc.line;
      dd.col = dn.name.loc.col;
      dd.global = vd->global;
      dd.alone = per_line[vd->loc.line] == 1 && dn.name.loc.line == vd->loc.line && dn.dims.empty();
      if (dn.init) {
        dd.has_init = true;
        dd.init_begin = f.offset_of(dn.init->loc);
      }
      decls_.emplace(dd.name, std::move(dd));
    }
  }
}

const DatDecl* Program::dat_decl(const std::string& upper_name) const {
  auto it = decls_.find(upper_name);
  return it == decls_.end() ? nullptr : &it->second;
}

namespace {

bool is_point_type(ast::BaseType b) {
  return b == ast::BaseType::E6Pos || b == ast::BaseType::Pos || b == ast::BaseType::Frame ||
         b == ast::BaseType::Axis || b == ast::BaseType::E6Axis;
}

bool is_motion_form(krl::FormKind k) {
  switch (k) {
    case krl::FormKind::Ptp:
    case krl::FormKind::Lin:
    case krl::FormKind::Circ:
    case krl::FormKind::Sptp:
    case krl::FormKind::Slin:
    case krl::FormKind::Scirc:
    case krl::FormKind::Spl:
      return true;
    default:
      return false;
  }
}

}  // namespace

std::string expr_text(const LoadedFile& f, const ast::Expr* e) {
  if (!e) return {};
  const std::size_t b = f.offset_of(e->loc);
  std::size_t end = b;
  int depth = 0;
  while (end < f.raw.size() && f.raw[end] != '\n' && f.raw[end] != '\r' && f.raw[end] != ';') {
    const char c = f.raw[end];
    if (c == '{' || c == '(' || c == '[') ++depth;
    if (c == '}' || c == ')' || c == ']') --depth;
    if (depth < 0 || (depth == 0 && (c == ',' || c == ' ' || c == '\t'))) break;
    ++end;
    if (depth == 0 && c == '}') break;
  }
  return f.raw.substr(b, end - b);
}

std::optional<PointSite> Program::resolve_point(const ast::Expr* e, std::string* text) {
  if (!e) return std::nullopt;
  *text = expr_text(src(), e);
  if (const auto* n = ast::dyn_cast<ast::NameRef>(e)) {
    const DatDecl* d = dat_decl(std::string(n->name.upper));
    if (!d || !d->has_init || !is_point_type(d->base)) return std::nullopt;
    if (dat().raw[d->init_begin] != '{') return std::nullopt;
    PointSite s;
    s.file = 1;
    s.name = d->name;
    s.agg_begin = d->init_begin;
    s.kind = (d->base == ast::BaseType::Axis || d->base == ast::BaseType::E6Axis)
                 ? PointKind::Axis
                 : PointKind::Cartesian;
    s.line = d->line;
    return s;
  }
  if (const auto* a = ast::dyn_cast<ast::AggregateExpr>(e)) {
    PointSite s;
    s.file = 0;
    s.agg_begin = src().offset_of(a->loc);
    if (src().raw[s.agg_begin] != '{') return std::nullopt;
    s.line = a->loc.line;
    const std::string ty(a->type.upper);
    bool axis = ty == "AXIS" || ty == "E6AXIS";
    if (ty.empty())
      for (const ast::AggregateField& fl : a->fields)
        if (fl.name.upper == "A1" || fl.name.upper == "A2" || fl.name.upper == "A3") axis = true;
    s.kind = axis ? PointKind::Axis : PointKind::Cartesian;
    return s;
  }
  return std::nullopt;
}

void Program::index_src() {
  const LoadedFile& f = src();
  const krl::FoldTree& folds = f.module->folds;
  std::vector<std::pair<const ast::MotionStmt*, std::pair<bool, int>>> found;
  // Walk every routine's statements in source order.
  struct Walker {
    std::vector<std::pair<const ast::MotionStmt*, std::pair<bool, int>>>& out;
    void body(std::span<ast::Stmt* const> b, bool spline, int depth) {
      for (const ast::Stmt* s : b) stmt(s, spline, depth);
    }
    void stmt(const ast::Stmt* s, bool spline, int depth) {
      if (!s) return;
      switch (s->kind) {
        case ast::StmtKind::Motion:
          out.push_back({static_cast<const ast::MotionStmt*>(s), {spline, depth}});
          break;
        case ast::StmtKind::If: {
          const auto* x = static_cast<const ast::IfStmt*>(s);
          body(x->then_body, spline, depth + 1);
          body(x->else_body, spline, depth + 1);
          break;
        }
        case ast::StmtKind::Switch:
          for (const ast::SwitchCase& c : static_cast<const ast::SwitchStmt*>(s)->cases)
            body(c.body, spline, depth + 1);
          break;
        case ast::StmtKind::For:
          body(static_cast<const ast::ForStmt*>(s)->body, spline, depth + 1);
          break;
        case ast::StmtKind::While:
          body(static_cast<const ast::WhileStmt*>(s)->body, spline, depth + 1);
          break;
        case ast::StmtKind::Repeat:
          body(static_cast<const ast::RepeatStmt*>(s)->body, spline, depth + 1);
          break;
        case ast::StmtKind::Loop:
          body(static_cast<const ast::LoopStmt*>(s)->body, spline, depth + 1);
          break;
        case ast::StmtKind::Spline:
          body(static_cast<const ast::SplineStmt*>(s)->segments, true, depth + 1);
          break;
        default:
          break;
      }
    }
  } walker{found};
  for (const ast::Routine* r : f.module->routines) walker.body(r->body, false, 0);
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return a.first->loc.line < b.first->loc.line ||
           (a.first->loc.line == b.first->loc.line && a.first->loc.col < b.first->loc.col);
  });
  int index = 0;
  for (const auto& [ms, info] : found) {
    Motion m;
    m.index = ++index;
    m.stmt = ms;
    m.line = ms->loc.line;
    m.col = ms->loc.col;
    m.in_spline = info.first;
    m.nesting = info.second;
    m.first_line = m.last_line = m.line;
    for (std::int32_t k = folds.innermost_at(m.line); k >= 0; k = folds.folds[k].parent) {
      const krl::Fold& fd = folds.folds[k];
      if (is_motion_form(fd.form.kind) && fd.end_line != 0) {
        m.fold = k;
        m.first_line = fd.begin_line;
        m.last_line = fd.end_line;
        break;
      }
    }
    m.target = resolve_point(ms->target, &m.target_text);
    if (ms->aux) m.aux = resolve_point(ms->aux, &m.aux_text);
    // Motion data used in the block (FDAT_ACT=FP1, STOOL2(FP1), LDAT_ACT=LCPDAT1 ...).
    if (has_dat()) {
      for (const krl::Token& t : f.tokens_on(m.first_line, m.last_line)) {
        if (t.kind != krl::Tok::Name) continue;
        const std::string n = krl::to_upper_ascii(krl::token_text(*f.file, t));
        const DatDecl* d = dat_decl(n);
        if (d && (d->type == "FDAT" || d->type == "PDAT" || d->type == "LDAT") &&
            std::find(m.data_refs.begin(), m.data_refs.end(), n) == m.data_refs.end())
          m.data_refs.push_back(n);
      }
    }
    motions_.push_back(std::move(m));
  }
}

std::vector<int> Program::select(const Selection& sel) const {
  if (sel.lines && sel.motions)
    throw EditError(Errc::BadOption, Where{src().path}, "give --lines or --motions, not both");
  std::vector<int> out;
  for (std::size_t i = 0; i < motions_.size(); ++i) {
    const Motion& m = motions_[i];
    bool in = true;
    if (sel.lines) in = m.first_line >= sel.lines->first && m.first_line <= sel.lines->second;
    if (sel.motions) in = m.index >= sel.motions->first && m.index <= sel.motions->second;
    if (in) out.push_back(static_cast<int>(i));
  }
  if (out.empty()) {
    std::string what = "no motion in the file";
    if (sel.lines)
      what = "no motion starts in lines " + std::to_string(sel.lines->first) + "-" +
             std::to_string(sel.lines->second);
    if (sel.motions)
      what = "no motion with index " + std::to_string(sel.motions->first) + "-" +
             std::to_string(sel.motions->second) + " (the file has " +
             std::to_string(motions_.size()) + ")";
    throw EditError(Errc::EmptySelection, Where{src().path}, what);
  }
  return out;
}

Aggregate Program::aggregate_at(const PointSite& site) const {
  const LoadedFile& f = file(site.file);
  std::string why;
  std::optional<Aggregate> a = parse_aggregate(f.raw, site.agg_begin, &why);
  if (!a) throw EditError(Errc::BadPoint, f.where(site.agg_begin), why);
  return *a;
}

std::optional<Aggregate> Program::dat_aggregate(const std::string& upper_name) const {
  const DatDecl* d = dat_decl(upper_name);
  if (!d || !d->has_init || dat().raw[d->init_begin] != '{') return std::nullopt;
  return parse_aggregate(dat().raw, d->init_begin);
}

void Program::add_edits(int file, std::vector<Edit> e) {
  for (Edit& x : e) edits_[file].push_back(std::move(x));
}

const krl::Fold* Program::fold_of(const Motion& m) const {
  if (m.fold < 0) return nullptr;
  return &files_[0]->module->folds.folds[m.fold];
}

}  // namespace krcell::edit
