// Checker stage: declarations (types, variables, constants, signals, EXT prototypes, imports),
// data lists and routine signatures.
#include <algorithm>

#include "krl/checker.h"

namespace krcell::krl::detail {

namespace {

std::string quoted(std::string_view s) {
  return "'" + std::string(s) + "'";
}

}  // namespace

// ---- types ---------------------------------------------------------------------------------

const Type* Checker::resolve_type_name(Ctx& c, Name n) {
  if (const Type* b = p.types.builtin(n)) return b;
  if (c.routine != nullptr) {
    if (const Type* const* t = c.routine->types.find(n)) return *t;
  }
  if (c.module != nullptr) {
    if (const Type* const* t = c.module->types.find(n)) return *t;
  }
  if (const Type* const* t = p.global_types.find(n)) return *t;
  return nullptr;
}

const Type* Checker::resolve_type(Ctx& c, const ast::TypeRef& t) {
  switch (t.base) {
    case ast::BaseType::None:
      return p.types.error();
    case ast::BaseType::Int:
      return p.types.int_type();
    case ast::BaseType::Real:
      return p.types.real_type();
    case ast::BaseType::Bool:
      return p.types.bool_type();
    case ast::BaseType::Char:
      return p.types.char_type();
    case ast::BaseType::Frame:
      return p.types.frame();
    case ast::BaseType::Pos:
      return p.types.pos();
    case ast::BaseType::E6Pos:
      return p.types.e6pos();
    case ast::BaseType::Axis:
      return p.types.axis();
    case ast::BaseType::E6Axis:
      return p.types.e6axis();
    case ast::BaseType::Named:
      break;
  }
  const Name n = p.names.intern(t.name.upper);
  if (const Type* r = resolve_type_name(c, n)) return r;
  report(Err::UnknownType, t.loc, quoted(t.name.text));
  return p.types.error();
}

const Type* Checker::resolve_spelling(const TypeSpelling& t, SourceLoc loc, std::string_view what) {
  const Name n = p.names.intern(t.base);
  const Type* base = p.types.builtin(n);
  if (base == nullptr) {
    if (const Type* const* g = p.global_types.find(n)) base = *g;
  }
  if (base == nullptr) {
    report(Err::UnknownType, loc,
           std::string(what) + ": type " + quoted(t.base) +
               " is not known to the checker (internal: missing in $OPERATE.DAT)");
    return p.types.error();
  }
  if (t.ndims == 0) return base;
  return p.types.array_of(base, t.ndims, t.dims);
}

const Type* Checker::with_dims(Ctx& c, const Type* base, std::span<ast::Expr* const> dims,
                               bool open_ok, SourceLoc loc) {
  if (dims.empty()) return base;
  std::uint32_t sizes[3] = {0, 0, 0};
  const std::size_t n = std::min<std::size_t>(dims.size(), 3);
  bool bad = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (dims[i] == nullptr) {
      if (!open_ok && !bad) {
        report(Err::ArrayDimension, loc, "an open dimension [] is only allowed for parameters");
        bad = true;
      }
      continue;
    }
    const auto v = const_int(c, dims[i]);
    if (!v || *v <= 0 || *v > 0x7fffffff) {
      if (!bad) report(Err::ArrayDimension, dims[i]->loc);
      bad = true;
      continue;
    }
    sizes[i] = static_cast<std::uint32_t>(*v);
  }
  if (base->is_error()) return base;
  if (base->is_array()) {
    report(Err::TypeMismatch, loc, "arrays of arrays are not possible; use a STRUC");
    return p.types.error();
  }
  return p.types.array_of(base, static_cast<std::uint8_t>(n), sizes);
}

void Checker::declare_type_decl(Ctx& c, const ast::Decl* d, TypeScope& into, bool global_scope) {
  const ast::Name* an = nullptr;
  if (const auto* s = ast::dyn_cast<ast::StrucDecl>(d)) an = &s->name;
  if (const auto* e = ast::dyn_cast<ast::EnumDecl>(d)) an = &e->name;
  if (an == nullptr || an->empty()) return;
  const Name n = p.names.intern(an->upper);
  if (p.types.builtin(n) != nullptr || n.data() == n_channel_.data()) {
    // $OPERATE.DAT restates the predefined structures; they are built in already.
    if (!c.system) report(Err::DualDeclaration, an->loc, quoted(an->text) + " is predefined");
    return;
  }
  Type* t = nullptr;
  if (const auto* s = ast::dyn_cast<ast::StrucDecl>(d)) {
    t = p.types.new_struc(n, an->loc);
    if (c.routine != nullptr) {
      // Routine-level types are completed at once (declare_routine runs after fill_strucs).
      strucs_.push_back({s, t, nullptr});
    } else {
      strucs_.push_back({s, t, &c});
    }
  } else {
    const auto* e = ast::dyn_cast<ast::EnumDecl>(d);
    t = p.types.new_enum(n, an->loc);
    for (const ast::Name& v : e->values) {
      const Name vn = p.names.intern(v.upper);
      if (t->enum_index(vn) >= 0) {
        report(Err::DualDeclaration, v.loc, "#" + std::string(v.text));
        continue;
      }
      t->values.push_back(vn);
      enum_owner_.insert(vn, t);
    }
  }
  t->system = c.system;
  auto [slot, inserted] = into.insert(n, t);
  if (!inserted && (*slot)->system != c.system) {
    // A backup's own $CONFIG.DAT (or another user data list) restates types that krcell ships
    // in its system modules (PDAT, FDAT, BAS_COMMAND ...): the user's declaration wins.
    if (!c.system) {
      *slot = t;
      if (global_scope && &into != &p.global_types) p.global_types.insert(n, t).first[0] = t;
    }
    return;
  }
  if (!inserted) {
    Diagnostic* dg = report(Err::DualDeclaration, an->loc, quoted(an->text));
    note(dg, (*slot)->decl, "first declared here");
    return;
  }
  if (global_scope && &into != &p.global_types) {
    auto [gslot, gins] = p.global_types.insert(n, t);
    if (!gins) {
      Diagnostic* dg = report(Err::DuplicateGlobal, an->loc, quoted(an->text));
      note(dg, (*gslot)->decl, "first declared here");
    }
  }
}

void Checker::declare_types(ModuleInfo& m) {
  if (m.dat == nullptr || m.dat->data == nullptr) return;
  auto& owned = type_ctxs_.emplace_back(std::make_unique<Ctx>());
  Ctx& c = *owned;
  c.module = &m;
  c.system = m.system;
  for (const ast::Decl* d : m.dat->data->decls) {
    if (d == nullptr) continue;
    if (d->kind != ast::DeclKind::Struc && d->kind != ast::DeclKind::Enum) continue;
    if (m.system_data) {
      declare_type_decl(c, d, p.global_types, true);
    } else {
      declare_type_decl(c, d, m.types, d->global);
    }
  }
}

void Checker::fill_struc(Ctx& c, const ast::StrucDecl* d, Type* t) {
  for (const ast::StrucComponent& comp : d->components) {
    const Type* ct = resolve_type(c, comp.type);
    ct = with_dims(c, ct, comp.dims, false, comp.name.loc);
    const Name cn = p.names.intern(comp.name.upper);
    if (t->component(cn) != nullptr) {
      report(Err::DualDeclaration, comp.name.loc, quoted(comp.name.text));
      continue;
    }
    t->components.push_back({cn, ct});
  }
}

namespace {

// Does `t` contain `target` (directly, in an array, or in a nested structure)?
bool contains(const Type* t, const Type* target, int depth) {
  if (depth > 64) return true;
  if (t->kind == TypeKind::Array) return contains(t->elem, target, depth + 1);
  if (t->kind != TypeKind::Struc) return false;
  if (t == target) return true;
  for (const Component& c : t->components) {
    if (contains(c.type, target, depth + 1)) return true;
  }
  return false;
}

}  // namespace

void Checker::check_recursion(const ast::StrucDecl* d, Type* t) {
  for (Component& comp : t->components) {
    if (contains(comp.type, t, 0)) {
      report(Err::StructureRecursive, d->name.loc, quoted(d->name.text));
      comp.type = p.types.error();
    }
  }
}

void Checker::fill_strucs() {
  for (const Pending& pd : strucs_) {
    if (pd.ctx != nullptr) fill_struc(*pd.ctx, pd.decl, pd.type);
  }
  for (const Pending& pd : strucs_) {
    if (pd.ctx != nullptr) check_recursion(pd.decl, pd.type);
  }
  strucs_.erase(std::remove_if(strucs_.begin(), strucs_.end(),
                               [](const Pending& pd) { return pd.ctx != nullptr; }),
                strucs_.end());
}

// ---- data lists ----------------------------------------------------------------------------

void Checker::declare_data(ModuleInfo& m) {
  if (m.dat == nullptr || m.dat->data == nullptr) return;
  Ctx c;
  c.module = &m;
  c.system = m.system;
  for (const ast::Decl* d : m.dat->data->decls) {
    if (d != nullptr) declare_decl(c, d, false, false);
  }
  // Manual 9.1: a data list may only consist of declarations and initializations.
  for (const ast::Stmt* s : m.dat->data->statements) {
    if (s != nullptr) report(Err::StatementInDataList, s->loc);
  }
}

void Checker::declare_decl(Ctx& c, const ast::Decl* d, bool in_routine, bool late) {
  if (in_routine && d->global && !c.system) {
    report(Err::GlobalOutsideDataList, d->loc);
  }
  switch (d->kind) {
    case ast::DeclKind::Var:
      declare_var(c, ast::dyn_cast<ast::VarDecl>(d), in_routine);
      break;
    case ast::DeclKind::Signal:
      declare_signal(c, ast::dyn_cast<ast::SignalDecl>(d), in_routine);
      break;
    case ast::DeclKind::Ext:
      declare_ext(c, ast::dyn_cast<ast::ExtDecl>(d), in_routine);
      break;
    case ast::DeclKind::Import:
      declare_import(c, ast::dyn_cast<ast::ImportDecl>(d));
      break;
    case ast::DeclKind::Struc:
    case ast::DeclKind::Enum:
      if (late && c.routine != nullptr) {
        declare_type_decl(c, d, c.routine->types, false);
        for (const Pending& pd : strucs_) fill_struc(c, pd.decl, pd.type);
        for (const Pending& pd : strucs_) check_recursion(pd.decl, pd.type);
        strucs_.clear();
      }
      break;  // data-list and routine types were declared before
    case ast::DeclKind::ArrayInit:
      if (in_routine) report(Err::StatementInDataList, d->loc, "array element initialization");
      break;  // checked with the initial values
  }
}

namespace {
bool is_param_name(const RoutineInfo* r, std::string_view upper) {
  if (r == nullptr || r->node == nullptr) return false;
  for (const ast::Param& pa : r->node->params) {
    if (pa.name.upper == upper) return true;
  }
  return false;
}
}  // namespace

void Checker::declare_var(Ctx& c, const ast::VarDecl* v, bool in_routine) {
  const Type* base = v->type.valid() ? resolve_type(c, v->type) : p.types.error();
  if (!v->has_decl && v->type.base == ast::BaseType::Named && !base->is_error() && !base->system &&
      !c.system) {
    // Manual 2.2.1: DECL is indispensable for freely definable STRUC and ENUM types; the
    // compiler takes `WELDTYPE S_PARA` for a subprogram call without brackets.
    report(Err::ParenExpected, v->loc, "DECL " + std::string(v->type.name.text) + " expected");
  }
  const bool dat_global = !in_routine && (v->global || (c.module && c.module->system_data));
  for (const ast::DeclaredName& dn : v->names) {
    if (dn.name.empty()) continue;
    const Name n = p.names.intern(dn.name.upper);
    if (n[0] == '$') {
      // $CONFIG.DAT of real controllers declares $ACT_GROUP (INT $ACT_GROUP='B0001').
      const bool config_sysvar =
          c.module && c.module->system_data && !in_routine && sysvar_index_.find(n) == nullptr;
      // $MACHINE.DAT (a backup's, or `krcell init`'s generated from the robot model) restates
      // table entries: DECL REAL $SOFTN_END[12] with element lines.
      const bool machine_sysvar =
          c.module && c.module->system_data && !in_routine && sysvar_index_.find(n) != nullptr;
      if (!in_routine && !c.system && !config_sysvar && !machine_sysvar) {
        report(Err::SystemVariableDeclared, dn.name.loc, quoted(dn.name.text));
        continue;
      }
      // A system data list restating a table entry: the table (access rights) wins.
      if (sysvar_index_.find(n) != nullptr) continue;
    }
    const bool param = in_routine && is_param_name(c.routine, dn.name.upper);
    const Type* t = with_dims(c, base, dn.dims, param, dn.name.loc);
    SymKind kind = SymKind::Variable;
    if (v->is_const) kind = SymKind::Constant;
    if (param) kind = SymKind::Parameter;
    Symbol* s = new_symbol(kind, n, t, dn.name.loc);
    s->decl = v;
    s->module = c.module ? c.module->id : kNoIndex;
    s->system_module = c.system;
    s->is_const = v->is_const;
    s->read_only = v->is_const;
    s->initialized = dn.init != nullptr;
    if (v->is_const) {
      if (dn.init == nullptr) {
        report(Err::ConstNotInitialized, dn.name.loc, quoted(dn.name.text));
      } else if (t == p.types.int_type()) {
        Ctx cc;  // constant folding needs no scope beyond literals and other constants
        cc.module = c.module;
        cc.routine = c.routine;
        if (auto val = const_int(cc, dn.init)) {
          s->has_int_value = true;
          s->int_value = *val;
        }
      }
    }
    const_cast<ast::DeclaredName&>(dn).sema_symbol = s->id;
    if (in_routine) {
      s->storage = Storage::Local;
      s->routine = c.routine->id;
      if (enter(c.routine->scope, s)) c.routine->locals.push_back(s);
    } else {
      s->storage = dat_global ? Storage::Global : Storage::DataList;
      s->global = dat_global;
      if (n[0] == '$') s->storage = Storage::System;
      if (enter(c.module->scope, s)) {
        c.module->data.push_back(s);
        if (dat_global) enter_global(s);
      }
    }
  }
}

void Checker::declare_signal(Ctx& c, const ast::SignalDecl* sd, bool in_routine) {
  if (sd->name.empty()) return;
  const Name n = p.names.intern(sd->name.upper);
  if (n[0] == '$') {
    if (!c.system && !in_routine) {
      report(Err::SystemVariableDeclared, sd->name.loc, quoted(sd->name.text));
      return;
    }
    if (sysvar_index_.find(n) != nullptr) return;  // e.g. SIGNAL $DIGIN3 ... in machine data
  }
  SignalInfo info;
  const Type* type = p.types.error();
  bool ok = true;
  auto analyse = [&](ast::Expr* e, IoKind& io, std::uint32_t& num) -> bool {
    if (auto* b = ast::dyn_cast<ast::BoolLit>(e)) {
      if (b->value) return false;
      io = IoKind::ConstFalse;
      b->sema_type = p.types.bool_type()->id;
      return true;
    }
    auto* ix = ast::dyn_cast<ast::IndexExpr>(e);
    if (ix == nullptr) {
      if (auto* nr = ast::dyn_cast<ast::NameRef>(e)) {
        // $DIGIN1..6 style group names: an INT input group.
        if (nr->name.upper.size() == 7 && nr->name.upper.substr(0, 6) == "$DIGIN") {
          io = IoKind::DigIn;
          expr(c, e);
          return true;
        }
      }
      return false;
    }
    auto* base = ast::dyn_cast<ast::NameRef>(ix->base);
    if (base == nullptr || ix->indices.size() != 1 || ix->indices[0] == nullptr) return false;
    const Name bn = p.names.intern(base->name.upper);
    if (bn.data() == n_in_.data())
      io = IoKind::In;
    else if (bn.data() == n_out_.data())
      io = IoKind::Out;
    else if (bn.data() == n_out_c_.data())
      io = IoKind::OutC;
    else if (bn.data() == n_anin_.data())
      io = IoKind::AnIn;
    else if (bn.data() == n_anout_.data())
      io = IoKind::AnOut;
    else
      return false;
    const auto v = const_int(c, ix->indices[0]);
    const std::int64_t limit = (io == IoKind::AnIn || io == IoKind::AnOut) ? 32 : 4096;
    if (!v || *v < 1 || *v > limit) {
      report(Err::SignalRange, ix->indices[0]->loc,
             v ? "number " + std::to_string(*v) + " outside 1.." + std::to_string(limit)
               : std::string("constant number expected"));
      num = 0;
    } else {
      num = static_cast<std::uint32_t>(*v);
    }
    // Annotate without the write/read checks of ordinary expressions.
    Symbol* sv = lookup_system(bn, base->loc);
    if (sv != nullptr) {
      base->sema_symbol = sv->id;
      base->sema_type = sv->type->id;
      if (sv->type->is_array()) ix->sema_type = sv->type->elem->id;
    }
    ix->indices[0]->sema_type = p.types.int_type()->id;
    return true;
  };
  IoKind io1 = IoKind::None;
  std::uint32_t first = 0;
  if (sd->first == nullptr || !analyse(sd->first, io1, first)) {
    report(Err::BadSignal, sd->first ? sd->first->loc : sd->loc);
    ok = false;
  }
  info.io = io1;
  info.first = info.last = first;
  if (ok && sd->last != nullptr) {
    IoKind io2 = IoKind::None;
    std::uint32_t last = 0;
    if (!analyse(sd->last, io2, last) || io2 != io1 || (io1 != IoKind::In && io1 != IoKind::Out)) {
      report(Err::BadSignal, sd->last->loc,
             io2 != io1 ? "both ends of TO must name the same I/O"
                        : "TO ranges are only possible on $IN and $OUT");
      ok = false;
    } else if (first != 0 && last != 0) {
      if (last < first) {
        report(Err::SignalRange, sd->last->loc, "inputs/outputs must be given in ascending order");
        ok = false;
      } else if (last - first + 1 > 32) {
        report(Err::SignalTooWide, sd->last->loc, std::to_string(last - first + 1) + " bits");
        ok = false;
      }
      info.last = last;
    }
  }
  if (ok) {
    switch (io1) {
      case IoKind::AnIn:
      case IoKind::AnOut:
        type = p.types.real_type();
        break;
      case IoKind::DigIn:
        type = p.types.int_type();
        break;
      default:
        type = sd->last != nullptr ? p.types.int_type() : p.types.bool_type();
        break;
    }
  }
  Symbol* s = new_symbol(SymKind::Signal, n, type, sd->name.loc);
  s->decl = sd;
  s->signal = info;
  s->module = c.module ? c.module->id : kNoIndex;
  s->system_module = c.system;
  s->read_only = io1 == IoKind::In || io1 == IoKind::AnIn || io1 == IoKind::DigIn;
  if (in_routine) {
    s->storage = Storage::Local;
    s->routine = c.routine->id;
    if (enter(c.routine->scope, s)) c.routine->locals.push_back(s);
  } else {
    const bool g = sd->global || (c.module && c.module->system_data);
    s->storage = g ? Storage::Global : Storage::DataList;
    s->global = g;
    if (enter(c.module->scope, s)) {
      c.module->data.push_back(s);
      if (g) enter_global(s);
    }
  }
}

const Type* Checker::type_of_proto_param(Ctx& c, const ast::ProtoParam& pp) {
  const Type* t = resolve_type(c, pp.type);
  if (pp.rank == 0 || t->is_error()) return t;
  const std::uint32_t open[3] = {0, 0, 0};
  return p.types.array_of(t, static_cast<std::uint8_t>(std::min<int>(pp.rank, 3)), open);
}

void Checker::declare_ext(Ctx& c, const ast::ExtDecl* e, bool in_routine) {
  if (e->name.empty()) return;
  RoutineInfo& r = p.routines.emplace_back();
  r.id = static_cast<std::uint32_t>(p.routines.size() - 1);
  r.name = p.names.intern(e->name.upper);
  r.module = c.module ? c.module->id : kNoIndex;
  r.function = e->is_function;
  r.prototype = true;
  r.proto_decl = e;
  r.system = c.system;
  r.return_type = e->is_function ? resolve_type(c, e->return_type) : p.types.void_type();
  if (e->is_function && !e->return_dims.empty()) {
    r.return_type = with_dims(c, r.return_type, e->return_dims, false, e->return_type.loc);
  }
  for (const ast::ProtoParam& pp : e->params) {
    Param prm;
    prm.type = type_of_proto_param(c, pp);
    prm.mode = pp.dir == ast::ParamDir::In ? ParamMode::In : ParamMode::Out;
    prm.loc = pp.loc;
    r.params.push_back(prm);
  }
  Symbol* s = new_symbol(SymKind::Routine, r.name, r.return_type, e->name.loc);
  s->decl = e;
  s->routine = r.id;
  s->module = r.module;
  s->system_module = c.system;
  r.symbol = s;
  prototypes_.push_back(&r);
  Scope& scope = in_routine ? c.routine->scope : c.module->scope;
  if (Symbol* const* old = scope.find(r.name); old != nullptr && (*old)->kind == SymKind::Routine) {
    return;  // the routine itself (or an earlier EXT) is already visible here
  }
  enter(scope, s);
}

void Checker::declare_import(Ctx& c, const ast::ImportDecl* d) {
  if (d->name.empty()) return;
  const Type* t = with_dims(c, resolve_type(c, d->type), d->dims, false, d->name.loc);
  Symbol* s = new_symbol(SymKind::Import, p.names.intern(d->name.upper), t, d->name.loc);
  s->decl = d;
  s->module = c.module ? c.module->id : kNoIndex;
  s->storage = Storage::DataList;
  if (c.routine != nullptr) {
    s->routine = c.routine->id;
    if (enter(c.routine->scope, s)) c.routine->locals.push_back(s);
  } else if (c.module != nullptr) {
    if (enter(c.module->scope, s)) c.module->data.push_back(s);
  }
  imports_.push_back({s, d});
}

void Checker::resolve_imports() {
  for (const PendingImport& pi : imports_) {
    const ast::ImportDecl* d = pi.decl;
    if (d->module.empty() || d->variable.empty()) continue;  // the parser reported it (8230)
    const ModuleInfo* m = p.find_module(d->module.upper);
    if (m == nullptr || m->dat == nullptr) {
      report(Err::ImportNotFound, d->module.loc, "data list " + std::string(d->module.text));
      pi.sym->type = pi.sym->type;  // keeps the declared type
      continue;
    }
    if (!m->is_public && !m->system_data) {
      Diagnostic* dg = report(Err::PublicNeeded, d->module.loc, std::string(d->module.text));
      if (m->dat->data != nullptr) note(dg, m->dat->data->loc, "data list declared here");
    }
    Symbol* const* target = m->scope.find(p.names.intern(d->variable.upper));
    if (target == nullptr || (*target)->kind == SymKind::Routine) {
      report(Err::ImportNotFound, d->variable.loc,
             std::string(d->module.text) + ".." + std::string(d->variable.text));
      continue;
    }
    pi.sym->import_target = *target;
    if (!pi.sym->type->is_error() && !(*target)->type->is_error() &&
        pi.sym->type != (*target)->type) {
      Diagnostic* dg = report(Err::ImportMismatch, d->loc,
                              type_name(pi.sym->type) + " against " + type_name((*target)->type));
      note(dg, (*target)->loc, "variable declared here");
    }
  }
  imports_.clear();
}

void Checker::check_data_initializers(ModuleInfo& m) {
  if (!imports_.empty()) resolve_imports();
  if (m.dat == nullptr || m.dat->data == nullptr) return;
  Ctx c;
  c.module = &m;
  c.system = m.system;
  for (const ast::Decl* d : m.dat->data->decls) {
    if (d == nullptr) continue;
    if (const auto* v = ast::dyn_cast<ast::VarDecl>(d)) {
      for (const ast::DeclaredName& dn : v->names) {
        if (dn.init == nullptr) continue;
        const Symbol* s = p.symbol(dn.sema_symbol);
        const Type* t = s != nullptr ? s->type : p.types.error();
        expect_assignable(c, t, dn.init, dn.init->loc, Err::BadInitializer);
      }
    } else if (const auto* ai = ast::dyn_cast<ast::ArrayInitDecl>(d)) {
      if (ai->target == nullptr || ai->value == nullptr) continue;
      const Type* t = target(c, ai->target, false);
      expect_assignable(c, t, ai->value, ai->value->loc, Err::BadInitializer);
    }
  }
}

// ---- routines ------------------------------------------------------------------------------

void Checker::declare_routine(ModuleInfo& m, RoutineInfo& r) {
  const ast::Routine* ar = r.node;
  Ctx c;
  c.module = &m;
  c.routine = &r;
  c.submit = m.submit;
  c.system = m.system;
  // Types first (a variable may use a STRUC declared further down the declaration section).
  for (const ast::Decl* d : ar->decls) {
    if (d == nullptr) continue;
    if (d->kind == ast::DeclKind::Struc || d->kind == ast::DeclKind::Enum) {
      if (d->global && !c.system) report(Err::GlobalOutsideDataList, d->loc);
      declare_type_decl(c, d, r.types, false);
    }
  }
  for (const Pending& pd : strucs_) fill_struc(c, pd.decl, pd.type);
  for (const Pending& pd : strucs_) check_recursion(pd.decl, pd.type);
  strucs_.clear();
  for (const ast::Decl* d : ar->decls) {
    if (d == nullptr || d->kind == ast::DeclKind::Struc || d->kind == ast::DeclKind::Enum) {
      continue;
    }
    declare_decl(c, d, true, false);
  }
  // Return type.
  if (ar->is_function) {
    r.return_type = resolve_type(c, ar->return_type);
    if (!ar->return_dims.empty()) {
      r.return_type = with_dims(c, r.return_type, ar->return_dims, false, ar->return_type.loc);
    }
  }
  const_cast<Symbol*>(r.symbol)->type = r.return_type;
  // Parameters: the DEF line names them, the declaration section gives their types.
  std::uint16_t index = 0;
  for (const ast::Param& pa : ar->params) {
    Param prm;
    prm.name = p.names.intern(pa.name.upper);
    prm.mode = pa.dir == ast::ParamDir::In ? ParamMode::In : ParamMode::Out;
    prm.loc = pa.name.loc;
    Symbol* const* s = r.scope.find(prm.name);
    if (s == nullptr || (*s)->kind != SymKind::Parameter) {
      report(Err::ParameterDeclared, pa.name.loc, quoted(pa.name.text));
      prm.type = p.types.error();
      // Enter it anyway so that uses in the body do not cascade into 2135.
      if (s == nullptr) {
        Symbol* ps = new_symbol(SymKind::Parameter, prm.name, p.types.error(), pa.name.loc);
        ps->routine = r.id;
        ps->module = m.id;
        ps->mode = prm.mode;
        ps->param_index = index;
        r.scope.insert(prm.name, ps);
        prm.symbol = ps;
      }
    } else {
      (*s)->mode = prm.mode;
      (*s)->param_index = index;
      prm.type = (*s)->type;
      prm.symbol = *s;
    }
    r.params.push_back(prm);
    ++index;
  }
}

// ---- builtins ------------------------------------------------------------------------------

RoutineInfo* Checker::new_builtin(std::uint32_t index, SourceLoc loc) {
  const BuiltinEntry& b = builtins_[index];
  const Name n = p.names.intern(b.name);
  if (Symbol* const* s = p.globals.find(n); s != nullptr && (*s)->kind == SymKind::Routine) {
    return &p.routines[(*s)->routine];
  }
  ProtoSpelling ps;
  RoutineInfo& r = p.routines.emplace_back();
  r.id = static_cast<std::uint32_t>(p.routines.size() - 1);
  r.name = n;
  r.builtin = b.kind;
  r.global = true;
  r.system = true;
  r.return_type = p.types.void_type();
  const std::string what = "builtin " + std::string(b.name);
  if (!parse_prototype(b.prototype, ps)) {
    report(Err::UnknownType, loc, what + ": prototype not understood (internal, builtins.def)");
    r.builtin = BuiltinKind::Special;
  } else {
    r.function = ps.function;
    if (ps.function) r.return_type = resolve_spelling(ps.return_type, loc, what);
    for (const auto& pp : ps.params) {
      Param prm;
      prm.type = resolve_spelling(pp.type, loc, what);
      prm.mode = pp.mode;
      r.params.push_back(prm);
    }
    if (ps.variadic && r.builtin != BuiltinKind::Special) r.builtin = BuiltinKind::Variadic;
  }
  Symbol* s = new_symbol(SymKind::Routine, n, r.return_type, {});
  s->routine = r.id;
  s->global = true;
  s->storage = Storage::System;
  s->system_module = true;
  r.symbol = s;
  p.globals.insert(n, s);
  return &r;
}

}  // namespace krcell::krl::detail
