// Linker stage: groups files into modules, enters global names, links EXT/EXTFCT prototypes to
// the routines they declare, and drives the checker stages.
#include "krl/linker.h"

#include "krl/checker.h"

namespace krcell::krl {

// ---- Program -------------------------------------------------------------------------------

Program::Program() : types(names) {}

const Type* Program::type_of(const ast::Expr* e) const {
  return e == nullptr ? nullptr : types.by_id(e->sema_type);
}

const ModuleInfo* Program::find_module(std::string_view name) const {
  const Name n = names.find(name);
  if (n.data() == nullptr) return nullptr;
  for (const ModuleInfo& m : modules) {
    if (m.name.data() == n.data()) return &m;
  }
  return nullptr;
}

const RoutineInfo* Program::find_routine(std::string_view name, std::uint32_t module) const {
  const Name n = names.find(name);
  if (n.data() == nullptr) return nullptr;
  Symbol* const* s = nullptr;
  if (module < modules.size()) s = modules[module].scope.find(n);
  if (s == nullptr || (*s)->kind != SymKind::Routine) s = globals.find(n);
  if (s == nullptr || (*s)->kind != SymKind::Routine || (*s)->routine >= routines.size()) {
    return nullptr;
  }
  return &routines[(*s)->routine];
}

const Symbol* Program::find_data(std::string_view name, std::uint32_t module) const {
  const Name n = names.find(name);
  if (n.data() == nullptr) return nullptr;
  Symbol* const* s = nullptr;
  if (module < modules.size()) s = modules[module].scope.find(n);
  if (s == nullptr) s = globals.find(n);
  return s == nullptr ? nullptr : *s;
}

namespace detail {

// ---- Checker: setup and driver -------------------------------------------------------------

Checker::Checker(Program& prog, const SourceManager& sources, DiagnosticSink& d,
                 std::span<const std::string> host_prototypes)
    : p(prog), sm(sources), diags(d) {
  const auto sv = system_variables();
  for (std::uint32_t i = 0; i < sv.size(); ++i) {
    sysvar_index_.insert(p.names.intern(sv[i].name), i);
  }
  const auto bf = builtin_functions();
  builtins_.assign(bf.begin(), bf.end());
  for (std::uint32_t i = 0; i < bf.size(); ++i) {
    builtin_index_.insert(p.names.intern(bf[i].name), i);
  }
  // Host functions (vm/host_functions.h) by their prototype; a name the system already has
  // keeps the system's meaning. The texts outlive the checker (CheckResult keeps them).
  for (const std::string& proto : host_prototypes) {
    ProtoSpelling ps;
    if (!parse_prototype(proto, ps) || ps.name.empty()) continue;
    if (builtin_index_.find(p.names.intern(ps.name)) != nullptr) continue;
    builtins_.push_back(BuiltinEntry{ps.name, BuiltinKind::Host, proto});
    builtin_index_.insert(p.names.intern(ps.name),
                          static_cast<std::uint32_t>(builtins_.size() - 1));
  }
  n_cycflag_ = p.names.intern("$CYCFLAG");
  n_out_c_ = p.names.intern("$OUT_C");
  n_in_ = p.names.intern("$IN");
  n_out_ = p.names.intern("$OUT");
  n_anin_ = p.names.intern("$ANIN");
  n_anout_ = p.names.intern("$ANOUT");
  n_pulse_ = p.names.intern("PULSE");
  n_channel_ = p.names.intern("CHANNEL");
  // CHANNEL: the type of predefined channels ($CMD, $FCT_CALL); opaque, not declarable.
  p.global_types.insert(n_channel_, p.types.new_struc(n_channel_, {}));
}

Diagnostic* Checker::report(Err e, SourceLoc loc, std::string detail) {
  return diags.report(e, loc, std::move(detail));
}

void Checker::note(Diagnostic* d, SourceLoc loc, std::string text) {
  if (d != nullptr) d->notes.push_back({loc, std::move(text)});
}

void Checker::run(std::span<const ast::Module* const> modules) {
  p.asts.assign(modules.begin(), modules.end());
  group_modules(modules);
  // System modules first, so that a user's name clashing with a shipped one is the one reported.
  std::vector<ModuleInfo*> order;
  for (ModuleInfo& m : p.modules) {
    if (m.system) order.push_back(&m);
  }
  for (ModuleInfo& m : p.modules) {
    if (!m.system) order.push_back(&m);
  }
  for (ModuleInfo* m : order) declare_types(*m);
  fill_strucs();
  declare_global_routines();
  for (ModuleInfo* m : order) declare_data(*m);
  for (ModuleInfo* m : order) {
    for (std::uint32_t r : m->routines) declare_routine(*m, p.routines[r]);
  }
  for (ModuleInfo* m : order) check_data_initializers(*m);
  link_prototypes();
  for (ModuleInfo* m : order) {
    for (std::uint32_t r : m->routines) check_routine(*m, p.routines[r]);
  }
  check_interrupt_only();
  check_file_names();
  // System variables the controller itself reads or the cell writes (program run mode,
  // override, mode, pointers to the robot's position) exist whether or not a module names them.
  for (const char* n : {"$PRO_MODE", "$OV_PRO", "$MODE_OP", "$ADVANCE", "$POS_ACT", "$AXIS_ACT",
                        "$VEL_ACT", "$TOOL", "$BASE"}) {
    lookup_system(p.names.intern(n), {});
  }
}

// ---- modules -------------------------------------------------------------------------------

void Checker::group_modules(std::span<const ast::Module* const> modules) {
  NameMap<std::uint32_t> by_name;
  for (const ast::Module* am : modules) {
    if (am == nullptr || am->kind == FileKind::Other) continue;
    const Name n = p.names.intern(am->name);
    std::uint32_t idx;
    if (const std::uint32_t* found = by_name.find(n)) {
      idx = *found;
    } else {
      idx = static_cast<std::uint32_t>(p.modules.size());
      ModuleInfo& m = p.modules.emplace_back();
      m.id = idx;
      m.name = n;
      m.system_data = !n.empty() && n[0] == '$';
      by_name.insert(n, idx);
    }
    ModuleInfo& m = p.modules[idx];
    const bool is_dat = am->kind == FileKind::Dat;
    const ast::Module*& slot = is_dat ? m.dat : m.src;
    if (slot != nullptr) {
      // Two files for the same module (e.g. A.SRC and A.SUB, or the same file twice).
      const SourceLoc here{am->file ? am->file->id : 0, 1, 1};
      const SourceLoc there{slot->file ? slot->file->id : 0, 1, 1};
      Diagnostic* d = report(Err::DuplicateGlobal, here, "module " + std::string(n));
      note(d, there, "first defined here");
      continue;
    }
    slot = am;
    if (am->file != nullptr && am->file->system) m.system = true;
    if (!is_dat) m.submit = am->kind == FileKind::Sub;
    if (is_dat && am->data != nullptr) m.is_public = am->data->is_public;
  }
}

void Checker::declare_global_routines() {
  for (ModuleInfo& m : p.modules) {
    if (m.src == nullptr) continue;
    for (std::size_t i = 0; i < m.src->routines.size(); ++i) {
      const ast::Routine* ar = m.src->routines[i];
      if (ar == nullptr || ar->name.empty()) continue;
      RoutineInfo& r = p.routines.emplace_back();
      r.id = static_cast<std::uint32_t>(p.routines.size() - 1);
      r.name = p.names.intern(ar->name.upper);
      r.module = m.id;
      r.node = ar;
      r.function = ar->is_function;
      r.main = i == 0;
      r.global = r.main || ar->global;
      r.submit = m.submit;
      r.system = m.system;
      r.return_type = p.types.void_type();
      Symbol* s = new_symbol(SymKind::Routine, r.name, p.types.void_type(), ar->name.loc);
      s->module = m.id;
      s->routine = r.id;
      s->global = r.global;
      s->system_module = m.system;
      r.symbol = s;
      const_cast<ast::Routine*>(ar)->sema_symbol = s->id;
      m.routines.push_back(r.id);
      if (!enter(m.scope, s)) continue;
      if (r.global) enter_global(s);
    }
  }
}

bool Checker::enter(Scope& scope, Symbol* s) {
  auto [slot, inserted] = scope.insert(s->name, s);
  if (inserted) return true;
  Diagnostic* d = report(Err::DualDeclaration, s->loc, "'" + std::string(s->name) + "'");
  note(d, (*slot)->loc, "first declared here");
  return false;
}

bool Checker::enter_global(Symbol* s) {
  auto [slot, inserted] = p.globals.insert(s->name, s);
  if (inserted) return true;
  if (*slot == s) return true;
  if ((*slot)->system_module != s->system_module) {
    // A user module restates a global that krcell ships in a system module (a backup's
    // $CONFIG.DAT has DEF_VEL_ORI1 ...): the user's declaration wins, without a diagnostic.
    if (!s->system_module) *slot = s;
    return !s->system_module;
  }
  const Err e = (*slot)->module == s->module ? Err::DualDeclaration : Err::DuplicateGlobal;
  Diagnostic* d = report(e, s->loc, "'" + std::string(s->name) + "'");
  note(d, (*slot)->loc, "first declared here");
  return false;
}

Symbol* Checker::new_symbol(SymKind k, Name n, const Type* t, SourceLoc loc) {
  Symbol& s = p.symbols.emplace_back();
  s.id = static_cast<std::uint32_t>(p.symbols.size());
  s.kind = k;
  s.name = n;
  s.type = t;
  s.loc = loc;
  return &s;
}

// ---- prototypes ----------------------------------------------------------------------------

namespace {

std::string describe(const RoutineInfo& r) {
  std::string s = r.function ? "EXTFCT " + type_name(r.return_type) + " " : "EXT ";
  s += std::string(r.name) + "(";
  for (std::size_t i = 0; i < r.params.size(); ++i) {
    if (i) s += ", ";
    s += type_name(r.params[i].type);
    s += r.params[i].mode == ParamMode::In ? ":IN" : ":OUT";
  }
  return s + ")";
}

}  // namespace

void Checker::link_prototypes() {
  for (RoutineInfo* proto : prototypes_) {
    const RoutineInfo* impl = nullptr;
    if (Symbol* const* s = p.globals.find(proto->name);
        s != nullptr && (*s)->kind == SymKind::Routine) {
      impl = &p.routines[(*s)->routine];
    } else if (const std::uint32_t* b = builtin_index_.find(proto->name)) {
      impl = new_builtin(*b, proto->symbol->loc);
    }
    if (impl == nullptr || impl->prototype) continue;  // reported at calls (8701)
    proto->impl = impl;
    std::string why;
    if (proto->function != impl->function) {
      why = proto->function ? "declared as a function, defined as a subprogram"
                            : "declared as a subprogram, defined as a function";
    } else if (proto->function && proto->return_type != impl->return_type &&
               !proto->return_type->is_error() && !impl->return_type->is_error()) {
      why = "return type " + type_name(proto->return_type) + " differs from " +
            type_name(impl->return_type);
    } else if (impl->builtin != BuiltinKind::Variadic && impl->builtin != BuiltinKind::Special &&
               proto->params.size() != impl->params.size()) {
      why = std::to_string(proto->params.size()) + " parameters declared, " +
            std::to_string(impl->params.size()) + " defined";
    } else {
      const std::size_t n = std::min(proto->params.size(), impl->params.size());
      for (std::size_t i = 0; i < n && why.empty(); ++i) {
        const Param& a = proto->params[i];
        const Param& b = impl->params[i];
        if (a.mode != b.mode) {
          why = "parameter " + std::to_string(i + 1) + " is " +
                (a.mode == ParamMode::In ? "IN" : "OUT") + " in the declaration";
        } else if (a.mode == ParamMode::In && !a.type->is_array() && !b.type->is_array()) {
          // IN parameters allow type matching (INT <-> REAL, geometric conversions).
          const Assign m = assignable(b.type, a.type);
          if (m != Assign::Ok && m != Assign::Converted) {
            why = "parameter " + std::to_string(i + 1) + ": " + type_name(a.type) +
                  " cannot be passed as " + type_name(b.type);
          }
        } else if (!identical_for_reference(b.type, a.type) ||
                   !identical_for_reference(a.type, b.type)) {
          why = "parameter " + std::to_string(i + 1) + ": " + type_name(a.type) +
                " is not identical to " + type_name(b.type);
        }
      }
    }
    if (!why.empty()) {
      Diagnostic* d =
          report(Err::PrototypeMismatch, proto->symbol->loc, describe(*proto) + ": " + why);
      if (impl->symbol != nullptr && impl->symbol->loc.valid()) {
        note(d, impl->symbol->loc, "routine defined here");
      }
    }
  }
}

// ---- file names ----------------------------------------------------------------------------

void Checker::check_file_names() {
  for (const ModuleInfo& m : p.modules) {
    if (m.dat != nullptr && m.dat->data != nullptr && !m.dat->data->name.empty() &&
        m.dat->data->name.upper != m.name) {
      report(
          Err::DatNameMismatch, m.dat->data->name.loc,
          "DEFDAT " + std::string(m.dat->data->name.text) + " in " + std::string(m.name) + ".DAT");
    }
    if (m.src != nullptr && !m.src->routines.empty() && m.src->routines[0] != nullptr &&
        !m.src->routines[0]->name.empty() && m.src->routines[0]->name.upper != m.name) {
      report(Err::DefNameMismatch, m.src->routines[0]->name.loc,
             "DEF " + std::string(m.src->routines[0]->name.text) + " in " + std::string(m.name));
    }
    if (m.src == nullptr && m.dat != nullptr && !m.system && !m.system_data && !m.is_public &&
        m.dat->data != nullptr) {
      report(Err::DataListWithoutSource, m.dat->data->loc, std::string(m.name) + ".DAT");
    }
  }
}

}  // namespace detail

// ---- entry point ---------------------------------------------------------------------------

std::unique_ptr<Program> link_and_check(std::span<const ast::Module* const> modules,
                                        const SourceManager& sources, DiagnosticSink& diags,
                                        std::span<const std::string> host_prototypes) {
  auto prog = std::make_unique<Program>();
  detail::Checker c(*prog, sources, diags, host_prototypes);
  c.run(modules);
  return prog;
}

}  // namespace krcell::krl
