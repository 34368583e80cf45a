// Bytecode compiler: a checked krl::Program (AST annotated with types and symbols) to an Image.
#include <algorithm>
#include <bit>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <unordered_map>

#include "krl/ast.h"
#include "krl/program.h"
#include "vm/builtins.h"
#include "vm/image.h"

namespace krcell::vm {

using namespace krl;

std::uint32_t cell_count(const Type* t) {
  if (t == nullptr) return 0;
  switch (t->kind) {
    case TypeKind::Error:
    case TypeKind::Void:
      return 0;
    case TypeKind::Int:
    case TypeKind::Real:
    case TypeKind::Bool:
    case TypeKind::Char:
    case TypeKind::Enum:
      return 1;
    case TypeKind::String:
      return t->length;
    case TypeKind::Struc: {
      std::uint32_t n = 0;
      for (const auto& c : t->components) n += cell_count(c.type);
      return n;
    }
    case TypeKind::Array: {
      std::uint32_t n = cell_count(t->elem);
      for (std::uint8_t i = 0; i < t->ndims; ++i) n *= t->dims[i];
      return n;
    }
  }
  return 0;
}

const StaticVar* Image::find_static(std::string_view upper_name, std::string_view module) const {
  const StaticVar* any = nullptr;
  for (const auto& v : statics) {
    if (v.name != upper_name) continue;
    if (module.empty() || v.module == module) return &v;
    if (!any) any = &v;
  }
  return module.empty() ? any : nullptr;
}

std::int32_t Image::find_code(std::string_view upper_name) const {
  for (std::size_t i = 0; i < codes.size(); ++i) {
    if (codes[i].name == upper_name) return static_cast<std::int32_t>(i);
  }
  return -1;
}

namespace {

constexpr Ref ref_add(Ref r, std::uint32_t off) {
  return is_static(r) ? r - static_cast<Ref>(off) : r + static_cast<Ref>(off);
}

std::int32_t float_bits(double v) {
  return std::bit_cast<std::int32_t>(static_cast<float>(v));
}

/// A value somewhere in cells.
struct Operand {
  Ref ref = 0;
  std::uint32_t cells = 0;
};

/// An assignable place: a direct cell reference, or an address held in a register.
struct Place {
  bool indirect = false;
  Ref ref = 0;  ///< direct: the cells; indirect: the frame cell holding the address
  const Type* type = nullptr;
  /// An open-array parameter: the frame cell of its shape (count and stride per dimension, set
  /// by the caller); -1 otherwise.
  std::int32_t shape = -1;
};

/// An array type with an open dimension (`CHAR T[]`, `INT X[,]` parameters).
bool is_open_array(const Type* t) {
  if (t == nullptr || !t->is_array()) return false;
  for (std::uint32_t d = 0; d < t->ndims; ++d) {
    if (t->dims[d] == 0) return true;
  }
  return false;
}

/// Cells of a parameter: an address for OUT and arrays (plus count and stride per dimension for
/// an open array), else its value.
std::uint32_t param_cells(const Param& prm, std::uint32_t value_cells) {
  const bool by_ref = prm.mode == ParamMode::Out || (prm.type && prm.type->is_array());
  if (!by_ref) return std::max<std::uint32_t>(1, value_cells);
  return is_open_array(prm.type) ? 1 + 2 * prm.type->ndims : 1;
}

struct CompileError {
  Err code;
  SourceLoc loc;
  std::string detail;
};

class Compiler {
 public:
  Compiler(const Program& p, DiagnosticSink& diags, Image& img) : p_(p), diags_(diags), img_(img) {}

  void run() {
    img_.program = &p_;
    layout_statics();
    img_.routine_code.assign(p_.routines.size(), -1);
    // Reserve code slots first so calls can name their callee before it is compiled.
    for (const RoutineInfo& r : p_.routines) {
      if (r.node == nullptr || r.prototype) continue;
      img_.routine_code[r.id] = static_cast<std::int32_t>(img_.codes.size());
      img_.codes.emplace_back();
    }
    for (const RoutineInfo& r : p_.routines) {
      if (img_.routine_code[r.id] < 0) continue;
      compile_routine(r, img_.codes[static_cast<std::size_t>(img_.routine_code[r.id])]);
    }
    img_.module_init.assign(p_.modules.size(), -1);
    for (const ModuleInfo& m : p_.modules) compile_module_init(m);
    // Interrupt conditions and actions, as codes of their own (collected while compiling).
    for (std::size_t i = 0; i < deferred_interrupts_.size(); ++i) {
      compile_interrupt(deferred_interrupts_[i]);
    }
    for (const auto& [an, index, module] : deferred_analog_) compile_analog(an, index, module);
    for (const auto& [trig, index, module] : deferred_triggers_) {
      TriggerDecl& td = img_.triggers[index];
      td.code = fragment_or_reason("$TRIGGER_" + std::to_string(index + 1), module, false,
                                   "TRIGGER", td.unsupported, [&] {
                                     stmt(trig->action);
                                     stmt_start_ = true;
                                     emit(Op::RET, 0, 0, 0, 0, trig->action->loc);
                                   });
    }
    for (const auto& [expr, index, module] : deferred_cyc_) {
      Image::CycExpr& ce = img_.cyc_exprs[index];
      ce.code = fragment_or_reason("$CYCFLAG_" + std::to_string(index + 1), module, true,
                                   "$CYCFLAG", ce.unsupported, [&] {
                                     const Operand c = bool_value(expr);
                                     emit(Op::RET_VAL, c.ref, 1, 0, 0, expr->loc);
                                   });
    }
  }

  struct DeferredInterrupt {
    const ast::InterruptDeclStmt* decl;
    std::uint32_t index;
    /// Runtime variables of the declaring routine (symbol id, cell, by reference): a condition
    /// on them reads them through addresses bound at run time (InterruptDecl::outer).
    std::vector<std::tuple<std::uint32_t, std::uint32_t, bool>> locals;
  };

  /// First thing in an interrupt fragment's body: the declaring routine's runtime variables
  /// become by-reference cells 0..n-1 of the fragment (addresses filled in by the interpreter).
  void bind_outer_locals(const DeferredInterrupt& di) {
    InterruptDecl& decl = img_.interrupts[di.index];
    decl.outer.clear();
    std::uint32_t j = 0;
    for (const auto& [sym, cell, by_ref] : di.locals) {
      local_[sym] = Local{j++, true};
      decl.outer.emplace_back(cell, by_ref);
    }
    temp_base_ = next_temp_ = max_cells_ = j;
  }

  /// Compiles `body` as a parameterless code of its own in the given module.
  template <typename F>
  std::int32_t compile_fragment(std::string name, const std::string& module, bool function,
                                F&& body) {
    Code code;
    code.name = std::move(name);
    code.module = module;
    code.function = function;
    code.result_cells = function ? 1 : 0;
    code_ = &code;
    barrier_ = 0;
    routine_ = nullptr;
    local_.clear();
    labels_.clear();
    pending_gotos_.clear();
    loops_.clear();
    temp_base_ = next_temp_ = max_cells_ = 0;
    stmt_start_ = true;
    body();
    code.frame_cells = max_cells_;
    code_ = nullptr;
    img_.codes.push_back(std::move(code));
    return static_cast<std::int32_t>(img_.codes.size() - 1);
  }

  /// compile_fragment() for a code that may read statics only: a reference to a runtime variable
  /// of the declaring routine (a CompileError) adds nothing, returns -1 and says why.
  template <typename F>
  std::int32_t fragment_or_reason(std::string name, const std::string& module, bool function,
                                  const char* what, std::string& unsupported, F&& body) {
    const std::size_t codes_before = img_.codes.size();
    try {
      return compile_fragment(std::move(name), module, function, std::forward<F>(body));
    } catch (const CompileError& e) {
      img_.codes.resize(codes_before);
      code_ = nullptr;
      unsupported = std::string(what) + " on runtime variables (" + e.detail + ")";
      return -1;
    }
  }

  void compile_interrupt(const DeferredInterrupt& di) {
    InterruptDecl& decl = img_.interrupts[di.index];
    const std::string tag = std::to_string(di.index + 1);
    const std::size_t codes_before = img_.codes.size();
    decl.cond_code = fragment_or_reason(
        "$INT_WHEN_" + tag, decl.module, true, "interrupt", decl.unsupported, [&] {
          bind_outer_locals(di);
          const Operand c = bool_value(di.decl->condition);
          emit(Op::RET_VAL, c.ref, 1, 0, 0, di.decl->condition->loc);
        });
    if (decl.cond_code < 0) return;
    decl.action_code = fragment_or_reason("$INT_DO_" + tag, decl.module, false, "interrupt",
                                          decl.unsupported, [&] {
                                            bind_outer_locals(di);
                                            stmt(di.decl->action);
                                            stmt_start_ = true;
                                            emit(Op::RET, 0, 0, 0, 0, di.decl->action->loc);
                                          });
    if (decl.action_code < 0) {
      // Both or neither: the condition's code goes too.
      img_.codes.resize(codes_before);
      decl.cond_code = -1;
    }
  }

 private:
  // ---- statics ------------------------------------------------------------------------------

  std::uint32_t add_static(const Symbol* s, std::string name, std::string module, const Type* type,
                           bool system, bool persistent) {
    StaticVar v;
    v.first = img_.static_cells;
    v.count = std::max<std::uint32_t>(1, cell_count(type));
    v.symbol = s ? s->id : 0;
    v.name = std::move(name);
    v.module = std::move(module);
    v.type = type;
    v.system = system;
    v.persistent = persistent;
    v.constant = s && s->is_const;
    img_.static_cells += v.count;
    img_.static_owner.resize(img_.static_cells, static_cast<std::uint32_t>(img_.statics.size()));
    img_.statics.push_back(std::move(v));
    return static_cast<std::uint32_t>(img_.statics.size() - 1);
  }

  /// The static variable of a system variable name, allocated on first use.
  const StaticVar& system_static(std::string_view name, const Type* type) {
    const std::string key(name);
    auto it = sys_static_.find(key);
    if (it == sys_static_.end()) {
      it = sys_static_.emplace(key, add_static(nullptr, key, "", type, true, false)).first;
    }
    return img_.statics[it->second];
  }

  void layout_statics() {
    // The I/O image first, at fixed places: $IN, $OUT (4096 bits each), $ANIN, $ANOUT (32 REAL).
    TypeTable& tt = const_cast<TypeTable&>(p_.types);
    std::uint32_t bits[3] = {4096, 0, 0};
    std::uint32_t chans[3] = {32, 0, 0};
    system_static("$IN", tt.array_of(tt.bool_type(), 1, bits));
    system_static("$OUT", tt.array_of(tt.bool_type(), 1, bits));
    system_static("$ANIN", tt.array_of(tt.real_type(), 1, chans));
    system_static("$ANOUT", tt.array_of(tt.real_type(), 1, chans));
    // Signals for GET_SIG_INF: the program's, then the controller's PLC interface as a KR C
    // without a PLC has it ($MOVE_ENABLE on $IN[1025], always TRUE; the other interface inputs
    // on $IN[1026], always FALSE).
    for (const Symbol& s : p_.symbols) {
      if (s.kind != SymKind::Signal || s.signal.first == 0) continue;
      if (s.signal.io != IoKind::In && s.signal.io != IoKind::Out) continue;
      img_.signals.push_back(SignalInfo{std::string(s.name), s.signal.io == IoKind::Out, false,
                                        s.signal.first, s.signal.width()});
    }
    for (std::string_view n :
         {"$EXT_START", "$DRIVES_ON", "$DRIVES_OFF", "$CONF_MESS", "$I_O_ACT"}) {
      img_.signals.push_back(SignalInfo{std::string(n), false, true, 1026, 1});
    }
    img_.signals.push_back(SignalInfo{"$MOVE_ENABLE", false, true, 1025, 1});
    // The variables the controller reads for every motion and writes from the main run exist
    // whether or not the program names them.
    static constexpr std::string_view kMotionVars[] = {
        "$VEL_AXIS",     "$ACC_AXIS",   "$VEL",         "$ACC",      "$APO",
        "$ORI_TYPE",     "$CIRC_TYPE",  "$IPO_MODE",    "$TOOL",     "$BASE",
        "$ROBROOT",      "$SINGUL_POS", "$ADVANCE",     "$OV_PRO",   "$POS_ACT",
        "$AXIS_ACT",     "$VEL_ACT",    "$TOOL_C",      "$BASE_C",   "$IPO_MODE_C",
        "$POS_INT",      "$AXIS_INT",   "$MODE_OP",     "$PRO_MODE", "$POS_BACK",
        "$POS_FOR",      "$POS_RET",    "$AXIS_BACK",   "$AXIS_FOR", "$AXIS_RET",
        "$WORLD",        "$NULLFRAME",  "$AXIS_ACTMOD", "$TECHIN",   "$POS_ACT_MES",
        "$AXIS_ACT_MEAS"};
    for (const Symbol& s : p_.symbols) {
      if (s.kind != SymKind::SystemVar) continue;
      for (std::string_view n : kMotionVars) {
        if (s.name == n) system_static(s.name, s.type);
      }
    }
    // $POS_INT/$AXIS_INT are copies of $POS_ACT/$AXIS_ACT (same types) made by the interpreter.
    for (const auto& [intv, act] : {std::pair<std::string, std::string>{"$POS_INT", "$POS_ACT"},
                                    {"$AXIS_INT", "$AXIS_ACT"}}) {
      auto it = sys_static_.find(intv);
      if (it != sys_static_.end()) system_static(act, img_.statics[it->second].type);
    }
    for (const Symbol& s : p_.symbols) {
      if (s.kind != SymKind::Variable && s.kind != SymKind::Constant) continue;
      if (s.storage == Storage::DataList || s.storage == Storage::Global) {
        const ModuleInfo* m = s.module < p_.modules.size() ? &p_.modules[s.module] : nullptr;
        const bool persistent = m && m->dat != nullptr && !s.is_const;
        sym_static_[s.id] = add_static(&s, std::string(s.name), m ? std::string(m->name) : "",
                                       s.type, false, persistent);
      }
    }
  }

  // ---- routines -----------------------------------------------------------------------------

  void compile_routine(const RoutineInfo& r, Code& code) {
    code_ = &code;
    barrier_ = 0;
    routine_ = &r;
    code.name = std::string(r.name);
    code.module = r.module < p_.modules.size() ? std::string(p_.modules[r.module].name) : "";
    code.routine = r.id;
    code.function = r.function;
    code.result_cells = r.function ? cell_count(r.return_type) : 0;
    local_.clear();
    labels_.clear();
    pending_gotos_.clear();
    loops_.clear();
    // Parameters first, in order: OUT (and arrays) by reference, IN by value.
    std::uint32_t cell = 0;
    for (const Param& prm : r.params) {
      const bool by_ref = prm.mode == ParamMode::Out || (prm.type && prm.type->is_array());
      const std::uint32_t n = param_cells(prm, cell_count(prm.type));
      if (prm.symbol) {
        local_[prm.symbol->id] =
            Local{cell, by_ref, is_open_array(prm.type) ? static_cast<std::int32_t>(cell + 1) : -1};
      }
      code.params.push_back(Code::ParamSlot{cell, n, by_ref});
      code.locals.push_back(
          CellName{cell, n, prm.symbol ? prm.symbol->id : 0, std::string(prm.name)});
      cell += n;
    }
    code.param_cells = cell;
    for (const Symbol* s : r.locals) {
      if (s->kind == SymKind::Parameter || local_.count(s->id)) continue;
      if (s->kind != SymKind::Variable && s->kind != SymKind::Constant) continue;
      const std::uint32_t n = std::max<std::uint32_t>(1, cell_count(s->type));
      local_[s->id] = Local{cell, false};
      code.locals.push_back(CellName{cell, n, s->id, std::string(s->name)});
      cell += n;
    }
    temp_base_ = cell;
    next_temp_ = cell;
    max_cells_ = cell;
    try {
      stmts(r.node->body);
      for (const auto& [pc, label] : pending_gotos_) {
        auto it = labels_.find(label);
        if (it == labels_.end()) throw CompileError{Err::CodegenInternal, {}, "label " + label};
        code.instrs[pc].a = static_cast<std::int32_t>(it->second);
      }
      const SourceLoc end = r.node->end_loc.valid() ? r.node->end_loc : r.node->loc;
      stmt_start_ = true;
      // END of a routine returns; in the program's first frame the interpreter ends the program.
      emit(r.function ? Op::NO_RETURN : Op::RET, 0, 0, 0, 0, end);
    } catch (const CompileError& e) {
      diags_.report(e.code, e.loc, e.detail);
      code.instrs.clear();
      code.pos.clear();
      stmt_start_ = true;
      emit(Op::UNSUPPORTED, unsupported(e.detail), 0, 0, 0, e.loc);
    }
    code.frame_cells = max_cells_;
    code_ = nullptr;
  }

  void compile_module_init(const ModuleInfo& m) {
    if (m.dat == nullptr || m.dat->data == nullptr) return;
    Code code;
    code.name = "$INIT_" + std::string(m.name);
    code.module = std::string(m.name);
    code_ = &code;
    barrier_ = 0;
    routine_ = nullptr;
    local_.clear();
    temp_base_ = next_temp_ = max_cells_ = 0;
    try {
      for (const ast::Decl* d : m.dat->data->decls) {
        stmt_start_ = true;
        if (const auto* v = ast::dyn_cast<ast::VarDecl>(d)) {
          for (const ast::DeclaredName& dn : v->names) {
            if (dn.init == nullptr || dn.sema_symbol == 0) continue;
            const Symbol* s = p_.symbol(dn.sema_symbol);
            if (!s) continue;
            auto it = sym_static_.find(s->id);
            if (it == sym_static_.end()) continue;
            const StaticVar& sv = img_.statics[it->second];
            Place dst{false, static_ref(sv.first), s->type};
            assign(dst, dn.init, dn.init->loc);
            reset_temps();
          }
        } else if (const auto* a = ast::dyn_cast<ast::ArrayInitDecl>(d)) {
          if (p_.type_of(a->target) == nullptr || p_.type_of(a->value) == nullptr) continue;
          Place dst = place(a->target);
          assign(dst, a->value, a->loc);
          reset_temps();
        }
      }
    } catch (const CompileError& e) {
      diags_.report(e.code, e.loc, e.detail);
      code.instrs.clear();
      code.pos.clear();
    }
    stmt_start_ = true;
    emit(Op::RET, 0, 0, 0, 0, m.dat->data->end_loc);
    code.frame_cells = max_cells_;
    code_ = nullptr;
    img_.module_init[m.id] = static_cast<std::int32_t>(img_.codes.size());
    img_.codes.push_back(std::move(code));
  }

  // ---- emission -----------------------------------------------------------------------------

  std::uint32_t emit(Op op, std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t d,
                     SourceLoc loc) {
    Instr in{op, static_cast<std::uint16_t>(stmt_start_ ? kStmtStart : 0), a, b, c, d};
    stmt_start_ = false;
    code_->instrs.push_back(in);
    code_->pos.push_back(CodePos{loc.file, loc.line, loc.col});
    return static_cast<std::uint32_t>(code_->instrs.size() - 1);
  }
  /// The next instruction's index. Taking it may make it a jump target: no instruction is fused
  /// across it (see store()).
  std::uint32_t here() {
    barrier_ = static_cast<std::uint32_t>(code_->instrs.size());
    return barrier_;
  }
  /// `jf target, cond` of a statement's condition; `cmp t,b,c; jf @x,t` becomes `jf.cmp @x,b,c`
  /// when nothing can jump between the two (the condition's temporary is dead after the jump).
  std::uint32_t emit_jf(std::int32_t target, Ref cond, SourceLoc loc) {
    const std::size_t n = code_->instrs.size();
    if (n > 0 && cond >= 0 && static_cast<std::uint32_t>(cond) >= temp_base_ && barrier_ < n) {
      Instr& last = code_->instrs[n - 1];
      Op fused = Op::kCount;
      switch (last.op) {
        case Op::EQ_I:
          fused = Op::JF_EQ_I;
          break;
        case Op::NE_I:
          fused = Op::JF_NE_I;
          break;
        case Op::LT_I:
          fused = Op::JF_LT_I;
          break;
        case Op::LE_I:
          fused = Op::JF_LE_I;
          break;
        case Op::GT_I:
          fused = Op::JF_GT_I;
          break;
        case Op::GE_I:
          fused = Op::JF_GE_I;
          break;
        case Op::EQ_R:
          fused = Op::JF_EQ_R;
          break;
        case Op::NE_R:
          fused = Op::JF_NE_R;
          break;
        case Op::LT_R:
          fused = Op::JF_LT_R;
          break;
        case Op::LE_R:
          fused = Op::JF_LE_R;
          break;
        case Op::GT_R:
          fused = Op::JF_GT_R;
          break;
        case Op::GE_R:
          fused = Op::JF_GE_R;
          break;
        default:
          break;
      }
      if (fused != Op::kCount && last.a == cond) {
        last.op = fused;
        last.a = target;
        return static_cast<std::uint32_t>(n - 1);
      }
    }
    return emit(Op::JF, target, cond, 0, 0, loc);
  }

  /// `jt target, cond`; an INT comparison just before it becomes the fused jump of the opposite
  /// comparison (`le.i t,b,c; jt @x,t` is `jf.gt.i @x,b,c`). REAL comparisons are not inverted
  /// (not (x > y) differs from x <= y for NaN).
  std::uint32_t emit_jt(std::int32_t target, Ref cond, SourceLoc loc) {
    const std::size_t n = code_->instrs.size();
    if (n > 0 && cond >= 0 && static_cast<std::uint32_t>(cond) >= temp_base_ && barrier_ < n) {
      Instr& last = code_->instrs[n - 1];
      Op fused = Op::kCount;
      switch (last.op) {
        case Op::EQ_I:
          fused = Op::JF_NE_I;
          break;
        case Op::NE_I:
          fused = Op::JF_EQ_I;
          break;
        case Op::LT_I:
          fused = Op::JF_GE_I;
          break;
        case Op::LE_I:
          fused = Op::JF_GT_I;
          break;
        case Op::GT_I:
          fused = Op::JF_LE_I;
          break;
        case Op::GE_I:
          fused = Op::JF_LT_I;
          break;
        default:
          break;
      }
      if (fused != Op::kCount && last.a == cond) {
        last.op = fused;
        last.a = target;
        return static_cast<std::uint32_t>(n - 1);
      }
    }
    return emit(Op::JT, target, cond, 0, 0, loc);
  }

  /// Whether `op` writes one result cell in operand a and nothing else.
  static bool writes_a_only(const Instr& in) {
    switch (in.op) {
      case Op::CONST:
      case Op::MOV:
      case Op::ADD_I:
      case Op::SUB_I:
      case Op::MUL_I:
      case Op::DIV_I:
      case Op::NEG_I:
      case Op::ADD_R:
      case Op::SUB_R:
      case Op::MUL_R:
      case Op::DIV_R:
      case Op::NEG_R:
      case Op::I2R:
      case Op::R2I:
      case Op::EQ_I:
      case Op::NE_I:
      case Op::LT_I:
      case Op::LE_I:
      case Op::GT_I:
      case Op::GE_I:
      case Op::EQ_R:
      case Op::NE_R:
      case Op::LT_R:
      case Op::LE_R:
      case Op::GT_R:
      case Op::GE_R:
      case Op::NOT:
      case Op::AND:
      case Op::OR:
      case Op::EXOR:
      case Op::B_NOT:
      case Op::B_AND:
      case Op::B_OR:
      case Op::B_EXOR:
        return true;
      case Op::LOADA:
        return in.c == 1;
      default:
        return false;
    }
  }
  /// `op t, ...; mov dst, t` with t a temporary of this statement becomes `op dst, ...` when
  /// nothing can jump between the two (t is dead after the store of a statement's value).
  static bool is_scalar(const Type* t) {
    return t != nullptr &&
           (t->kind == TypeKind::Int || t->kind == TypeKind::Real || t->kind == TypeKind::Bool ||
            t->kind == TypeKind::Char || t->kind == TypeKind::Enum);
  }
  bool fuse_into(Ref dst, Ref src) {
    const std::size_t n = code_->instrs.size();
    if (n == 0 || src < 0 || static_cast<std::uint32_t>(src) < temp_base_ || barrier_ >= n) {
      return false;
    }
    Instr& last = code_->instrs[n - 1];
    if (last.op == Op::CALL && last.c == src && last.d == 1 && dst >= 0) {
      // A function's scalar result (checked at its RETURN) straight into a frame cell.
      last.c = dst;
      return true;
    }
    if (last.a != src || !writes_a_only(last)) return false;
    last.a = dst;
    return true;
  }
  /// `index.cell t,b,i,d; storea [t],v,1` becomes `store.cell v,b,i,d` (and `index` becomes
  /// `store.index`) when the element's address is the last thing computed and nothing jumps to
  /// the store: one instruction for the common `A[I] = value`.
  bool fuse_store(Ref addr, Ref value) {
    const std::size_t n = code_->instrs.size();
    if (n == 0 || addr < 0 || static_cast<std::uint32_t>(addr) < temp_base_ || barrier_ >= n) {
      return false;
    }
    Instr& last = code_->instrs[n - 1];
    if (last.a != addr || value == addr) return false;
    if (last.op == Op::INDEX_CELL) {
      last.op = Op::STORE_CELL;
    } else if (last.op == Op::INDEX) {
      last.op = Op::STORE_INDEX;
    } else {
      return false;
    }
    last.a = value;
    return true;
  }
  void patch(std::uint32_t pc, std::uint32_t target) {
    code_->instrs[pc].a = static_cast<std::int32_t>(target);
  }

  Ref temp(std::uint32_t cells) {
    const Ref r = static_cast<Ref>(next_temp_);
    next_temp_ += std::max<std::uint32_t>(1, cells);
    max_cells_ = std::max(max_cells_, next_temp_);
    return r;
  }
  void reset_temps() { next_temp_ = temp_base_; }

  [[noreturn]] void fail(SourceLoc loc, std::string what) {
    throw CompileError{Err::CodegenUnsupported, loc, std::move(what)};
  }

  const Type* type_of(const ast::Expr* e) {
    const Type* t = p_.type_of(e);
    if (t == nullptr || t->is_error()) fail(e->loc, "expression not checked");
    return t;
  }

  // ---- statements ---------------------------------------------------------------------------

  void stmts(std::span<ast::Stmt* const> list) {
    for (const ast::Stmt* s : list) {
      const std::uint32_t start = here();
      const std::size_t loops = loops_.size();
      const std::uint32_t saved_base = temp_base_;
      stmt_start_ = true;
      continue_active_ = continue_next_;
      continue_next_ = false;
      adv_stop_done_ = false;
      try {
        stmt(s);
      } catch (const CompileError& e) {
        // A statement the code generator cannot translate yet becomes a runtime stop with the
        // reason, so the rest of the program still runs up to it.
        code_->instrs.resize(start);
        code_->pos.resize(start);
        std::erase_if(pending_gotos_, [&](const auto& g) { return g.first >= start; });
        loops_.resize(loops);
        temp_base_ = saved_base;
        stmt_start_ = true;
        emit(Op::UNSUPPORTED, unsupported(e.detail), 0, 0, 0, s->loc);
      }
      reset_temps();
    }
  }

  std::int32_t unsupported(std::string reason) {
    img_.unsupported.push_back(std::move(reason));
    return static_cast<std::int32_t>(img_.unsupported.size() - 1);
  }

  void stmt(const ast::Stmt* s) {
    using K = ast::StmtKind;
    const SourceLoc loc = s->loc;
    switch (s->kind) {
      case K::Assign: {
        const auto* a = ast::dyn_cast<ast::AssignStmt>(s);
        if (const auto group = signal_group(a->target)) {
          const Operand v = value_as(a->value, p_.types.int_type());
          emit(Op::SIG_SET, group->first, v.ref, static_cast<std::int32_t>(group->width), 0,
               a->value->loc);
          return;
        }
        if (out_c_assign(a)) return;
        const Place pl = place(a->target);
        assign(pl, a->value, loc);
        const std::string_view root = root_system_name(a->target);
        if (root == "$ANOUT") {
          // Manual 5.5.1: values beyond +-1.0 are cut off.
          emit(Op::CLIP_R, pl.ref, pl.indirect ? 1 : 0, 0, 0, loc);
        } else if (root == "$ADVANCE" && routine_ != nullptr && !pl.indirect) {
          // Manual 7.4: $ADVANCE=0 stops the advance run; not in interrupt programs (7.2).
          emit(Op::ADV_SET, pl.ref, 0, 0, 0, loc);
        } else if (root == "$CYCFLAG" && routine_ != nullptr) {
          const auto* ix = ast::dyn_cast<ast::IndexExpr>(a->target);
          if (ix && ix->indices.size() == 1 && ix->indices[0]) {
            const Operand i = value_as(ix->indices[0], p_.types.int_type());
            img_.cyc_exprs.emplace_back();
            deferred_cyc_.emplace_back(a->value, img_.cyc_exprs.size() - 1, code_->module);
            emit(Op::CYC_SET, i.ref, static_cast<std::int32_t>(img_.cyc_exprs.size() - 1), 0, 0,
                 loc);
          }
        }
        return;
      }
      case K::Call: {
        const auto* c = ast::dyn_cast<ast::CallStmt>(s);
        if (c->callee.upper == "PULSE" && c->args.size() == 3 && c->args[0] && c->args[1] &&
            c->args[2]) {
          // PULSE (output, level, seconds), manual 5.4: stops the advance run, unless CONTINUE
          // comes immediately before it.
          advance_stop(loc, false);
          const Place out = place(c->args[0]);
          Ref addr = out.ref;
          if (!out.indirect) {
            addr = temp(1);
            emit(Op::LEA, addr, out.ref, 0, 0, loc);
          }
          const Operand level = value_as(c->args[1], p_.types.bool_type());
          const Operand secs = value_as(c->args[2], p_.types.real_type());
          emit(Op::PULSE, addr, level.ref, secs.ref, 0, loc);
          return;
        }
        call(c->callee, c->sema_symbol, c->args, loc, nullptr);
        return;
      }
      case K::Goto: {
        const auto* g = ast::dyn_cast<ast::GotoStmt>(s);
        pending_gotos_.emplace_back(emit(Op::JMP, 0, 0, 0, 0, loc), std::string(g->label.upper));
        return;
      }
      case K::Label: {
        const auto* l = ast::dyn_cast<ast::LabelStmt>(s);
        labels_[std::string(l->label.upper)] = here();
        return;
      }
      case K::If: {
        const auto* i = ast::dyn_cast<ast::IfStmt>(s);
        const Operand c = bool_value(i->cond);
        const std::uint32_t jf = emit_jf(0, c.ref, loc);
        reset_temps();
        stmts(i->then_body);
        if (i->else_body.empty()) {
          patch(jf, here());
        } else {
          const std::uint32_t jend = emit(Op::JMP, 0, 0, 0, 0, i->else_loc);
          patch(jf, here());
          stmts(i->else_body);
          patch(jend, here());
        }
        return;
      }
      case K::Switch:
        return switch_stmt(ast::dyn_cast<ast::SwitchStmt>(s));
      case K::For:
        return for_stmt(ast::dyn_cast<ast::ForStmt>(s));
      case K::While: {
        // The condition at the bottom: `jmp cond; body: ...; cond: ...; jt body` runs one jump
        // per iteration instead of two. The condition is a statement start (stepping, pointers).
        const auto* w = ast::dyn_cast<ast::WhileStmt>(s);
        const std::uint32_t jcond = emit(Op::JMP, 0, 0, 0, 0, loc);
        loops_.emplace_back();
        const std::uint32_t body = here();
        stmts(w->body);
        patch(jcond, here());
        stmt_start_ = true;
        const Operand c = bool_value(w->cond);
        emit_jt(static_cast<std::int32_t>(body), c.ref, loc);
        reset_temps();
        close_loop();
        return;
      }
      case K::Repeat: {
        const auto* r = ast::dyn_cast<ast::RepeatStmt>(s);
        const std::uint32_t top = here();
        loops_.emplace_back();
        stmts(r->body);
        stmt_start_ = true;
        const Operand c = bool_value(r->cond);
        emit_jf(static_cast<std::int32_t>(top), c.ref, r->until_loc);
        close_loop();
        return;
      }
      case K::Loop: {
        const auto* l = ast::dyn_cast<ast::LoopStmt>(s);
        const std::uint32_t top = here();
        loops_.emplace_back();
        stmts(l->body);
        stmt_start_ = true;
        emit(Op::JMP, static_cast<std::int32_t>(top), 0, 0, 0, loc);
        close_loop();
        return;
      }
      case K::Exit:
        if (loops_.empty()) fail(loc, "EXIT outside a loop");
        loops_.back().push_back(emit(Op::JMP, 0, 0, 0, 0, loc));
        return;
      case K::WaitFor: {
        const auto* w = ast::dyn_cast<ast::WaitForStmt>(s);
        advance_stop(loc, true);
        const std::uint32_t top = here();
        WaitText text;
        const ast::Expr* index = nullptr;
        wait_text(w->cond, text, index);
        Ref index_ref = 0;
        if (index != nullptr) {
          text.has_index = true;
          index_ref = value_as(index, p_.types.int_type()).ref;
        }
        img_.wait_texts.push_back(std::move(text));
        const Operand c = bool_value(w->cond);
        emit(Op::WAIT_FOR, static_cast<std::int32_t>(top), c.ref,
             static_cast<std::int32_t>(img_.wait_texts.size()), index_ref, loc);
        return;
      }
      case K::WaitSec: {
        const auto* w = ast::dyn_cast<ast::WaitSecStmt>(s);
        advance_stop(loc, true);
        const Operand t = value_as(w->seconds, p_.types.real_type());
        emit(Op::WAIT_SEC, t.ref, 0, 0, 0, loc);
        return;
      }
      case K::Halt:
        advance_stop(loc, true);
        emit(Op::HALT, 0, 0, 0, 0, loc);
        return;
      case K::Continue:
        // Suppresses the advance-run stop of the next statement (manual 3.6: the next line).
        continue_next_ = true;
        return;
      case K::Return: {
        const auto* r = ast::dyn_cast<ast::ReturnStmt>(s);
        if (routine_ && routine_->function && r->value) {
          const Operand v = value_as(r->value, routine_->return_type);
          // A scalar result is checked at the RETURN (c = 1): an invalid value is an error there.
          emit(Op::RET_VAL, v.ref, static_cast<std::int32_t>(v.cells),
               is_scalar(routine_->return_type) ? 1 : 0, 0, r->value->loc);
        } else {
          emit(Op::RET, 0, 0, 0, 0, loc);
        }
        return;
      }
      case K::DeclStmt:
        return;
      case K::Motion:
        return motion_stmt(ast::dyn_cast<ast::MotionStmt>(s), ast::Approx::None, false);
      case K::Spline:
        return spline_stmt(ast::dyn_cast<ast::SplineStmt>(s));
      case K::InterruptDecl: {
        const auto* d = ast::dyn_cast<ast::InterruptDeclStmt>(s);
        if (d->priority == nullptr || d->condition == nullptr || d->action == nullptr) {
          fail(loc, "incomplete INTERRUPT DECL");
        }
        advance_stop(loc, false);
        const Operand prio = value_as(d->priority, p_.types.int_type());
        InterruptDecl decl;
        decl.global = d->global;
        decl.module = code_->module;
        decl.line = loc.line;
        img_.interrupts.push_back(std::move(decl));
        deferred_interrupts_.push_back(
            {d, static_cast<std::uint32_t>(img_.interrupts.size() - 1), {}});
        if (!d->global && routine_ != nullptr) {
          // Manual 7.1: valid at and below the declaring level, so its runtime variables exist
          // whenever the condition is evaluated.
          for (const auto& [sym, l] : local_) {
            deferred_interrupts_.back().locals.emplace_back(sym, l.cell, l.by_ref);
          }
          std::sort(deferred_interrupts_.back().locals.begin(),
                    deferred_interrupts_.back().locals.end());
        }
        emit(Op::INT_DECL, static_cast<std::int32_t>(img_.interrupts.size() - 1), prio.ref, 0, 0,
             loc);
        return;
      }
      case K::InterruptCtl: {
        const auto* c = ast::dyn_cast<ast::InterruptCtlStmt>(s);
        Ref n = 0;
        if (c->number != nullptr) n = value_as(c->number, p_.types.int_type()).ref;
        emit(Op::INT_CTL, static_cast<std::int32_t>(c->op), n, c->number == nullptr ? 1 : 0, 0,
             loc);
        return;
      }
      case K::Brake:
        emit(Op::BRAKE, ast::dyn_cast<ast::BrakeStmt>(s)->fast ? 1 : 0, 0, 0, 0, loc);
        return;
      case K::Resume:
        emit(Op::RESUME, 0, 0, 0, 0, loc);
        return;
      case K::Trigger: {
        const auto* t = ast::dyn_cast<ast::TriggerStmt>(s);
        if (t->position == nullptr || t->action == nullptr) fail(loc, "incomplete TRIGGER");
        const bool path = t->trigger == ast::TriggerKind::Path;
        const Operand pos =
            value_as(t->position, path ? p_.types.real_type() : p_.types.int_type());
        Operand delay{0, 0};
        if (t->delay != nullptr) {
          delay = value_as(t->delay, p_.types.real_type());
        } else {
          delay = constant(float_bits(0.0), loc);
        }
        TriggerDecl td;
        // A subprogram call runs like an interrupt routine; PULSE is an output (at once).
        td.call = t->action->kind == ast::StmtKind::Call &&
                  ast::dyn_cast<ast::CallStmt>(t->action)->callee.upper != "PULSE";
        if (const auto* pl = ast::dyn_cast<ast::IntLit>(t->priority)) {
          td.prio = static_cast<std::int32_t>(pl->value);
        } else if (const auto* u = ast::dyn_cast<ast::UnaryExpr>(t->priority)) {
          if (const auto* ul = ast::dyn_cast<ast::IntLit>(u->operand);
              ul && u->op == ast::UnaryOp::Neg) {
            td.prio = -static_cast<std::int32_t>(ul->value);
          }
        }
        img_.triggers.push_back(std::move(td));
        deferred_triggers_.emplace_back(t, img_.triggers.size() - 1, code_->module);
        emit(Op::TRIGGER, static_cast<std::int32_t>(img_.triggers.size() - 1), pos.ref, delay.ref,
             path ? 1 : 0, loc);
        return;
      }
      case K::Analog:
        return analog_stmt(ast::dyn_cast<ast::AnalogStmt>(s));
      case K::Confirm: {
        const auto* c = ast::dyn_cast<ast::ConfirmStmt>(s);
        if (c->number == nullptr) fail(loc, "CONFIRM without a number");
        const Operand n = value_as(c->number, p_.types.int_type());
        emit(Op::CONFIRM, n.ref, 0, 0, 0, loc);
        return;
      }
      case K::OnErrorProceed:
        fail(loc, "ON_ERROR_PROCEED (run-time error capture in $ERR is not part of this version)");
    }
  }

  /// The manual's message-window text for a WAIT FOR condition (4.3.1): inputs, outputs,
  /// flags, cyclical flags, timer flags, timers and signals, each optionally negated.
  void wait_text(const ast::Expr* cond, WaitText& out, const ast::Expr*& index) {
    bool negated = false;
    const ast::Expr* e = cond;
    for (;;) {
      if (const auto* u = ast::dyn_cast<ast::UnaryExpr>(e); u && u->op == ast::UnaryOp::Not) {
        negated = !negated;
        e = u->operand;
        continue;
      }
      if (const auto* b = ast::dyn_cast<ast::BinaryExpr>(e);
          b && (b->op == ast::BinaryOp::Eq || b->op == ast::BinaryOp::Ne)) {
        const auto* lit = ast::dyn_cast<ast::BoolLit>(b->rhs);
        if (lit != nullptr) {
          if (lit->value == (b->op == ast::BinaryOp::Ne)) negated = !negated;
          e = b->lhs;
          continue;
        }
      }
      break;
    }
    const std::string no = negated ? "not " : "";
    if (const auto* n = ast::dyn_cast<ast::NameRef>(e)) {
      const Symbol* sym = p_.symbol(n->sema_symbol);
      if (sym && sym->kind == SymKind::Signal) {
        out.prefix = "Waiting for " + no + std::string(sym->name);
        return;
      }
    }
    if (const auto* ix = ast::dyn_cast<ast::IndexExpr>(e);
        ix && ix->indices.size() == 1 && ix->indices[0] != nullptr) {
      const auto* n = ast::dyn_cast<ast::NameRef>(ix->base);
      const std::string_view name = n ? n->name.upper : std::string_view();
      const char* what = name == "$IN"           ? "input "
                         : name == "$OUT"        ? "output "
                         : name == "$FLAG"       ? "flag "
                         : name == "$CYCFLAG"    ? "cyclical flag "
                         : name == "$TIMER_FLAG" ? "Timer_Flag "
                                                 : nullptr;
      if (what != nullptr) {
        out.prefix = "Waiting for " + no + what;
        index = ix->indices[0];
        return;
      }
    }
    if (const auto* b = ast::dyn_cast<ast::BinaryExpr>(e); b && !negated) {
      const auto* ix = ast::dyn_cast<ast::IndexExpr>(b->lhs);
      const auto* n = ix ? ast::dyn_cast<ast::NameRef>(ix->base) : nullptr;
      const auto* lit = ast::dyn_cast<ast::IntLit>(b->rhs);
      if (n && n->name.upper == "$TIMER" && lit && ix->indices.size() == 1 && ix->indices[0] &&
          b->op >= ast::BinaryOp::Eq) {
        out.prefix = "Waiting until timer ";
        out.suffix = " " + std::string(ast::op_spelling(b->op)) + " " + std::to_string(lit->value);
        index = ix->indices[0];
        return;
      }
    }
    out.prefix = "Waiting for condition";
  }

  /// ADV_STOP before the first access of a statement to something that stops the advance run
  /// (once per statement; not in the statement after CONTINUE unless `always`, as for WAIT and
  /// HALT, which stop regardless). Data-list initialisation has no advance run.
  void advance_stop(SourceLoc loc, bool always) {
    if (routine_ == nullptr || adv_stop_done_ || (continue_active_ && !always)) return;
    emit(Op::ADV_STOP, 0, 0, 0, 0, loc);
    adv_stop_done_ = true;
  }

  /// The system variable an assignment target starts with ("$ANOUT" for $ANOUT[3], a SIGNAL on
  /// $ANOUT too), or empty.
  std::string_view root_system_name(const ast::Expr* e) const {
    for (;;) {
      if (const auto* ix = ast::dyn_cast<ast::IndexExpr>(e)) {
        e = ix->base;
      } else if (const auto* m = ast::dyn_cast<ast::MemberExpr>(e)) {
        e = m->base;
      } else {
        break;
      }
    }
    const auto* n = ast::dyn_cast<ast::NameRef>(e);
    if (n == nullptr) return {};
    const Symbol* s = p_.symbol(n->sema_symbol);
    if (s && s->kind == SymKind::Signal && s->signal.io == IoKind::AnOut) return "$ANOUT";
    return n->name.upper;
  }

  /// `$OUT_C[i] = b`: the value is frozen now and set by the main run.
  bool out_c_assign(const ast::AssignStmt* a) {
    const auto* ix = ast::dyn_cast<ast::IndexExpr>(a->target);
    const auto* n = ix ? ast::dyn_cast<ast::NameRef>(ix->base) : nullptr;
    if (n == nullptr || n->name.upper != "$OUT_C" || ix->indices.size() != 1 ||
        ix->indices[0] == nullptr) {
      return false;
    }
    const Operand i = value_as(ix->indices[0], p_.types.int_type());
    const Operand v = value_as(a->value, p_.types.bool_type());
    emit(Op::OUT_C, i.ref, v.ref, 0, 0, a->loc);
    return true;
  }

  /// Component offsets of a target aggregate type for MotionOp.
  static void motion_offsets(const Type* t, std::uint8_t& kind, std::int16_t off[8]) {
    static constexpr std::string_view kCart[8] = {"X", "Y", "Z", "A", "B", "C", "S", "T"};
    static constexpr std::string_view kAxis[8] = {"A1", "A2", "A3", "A4", "A5", "A6", "", ""};
    const std::string_view name = t->name;
    const bool axis = t->geo_group == 2;
    // motion::TargetKind: kAxis, kE6Axis, kPos, kE6Pos, kFrame
    kind = axis ? (name == "E6AXIS" ? 1 : 0) : (name == "E6POS" ? 3 : name == "FRAME" ? 4 : 2);
    const std::string_view* names = axis ? kAxis : kCart;
    std::uint32_t o = 0;
    for (const auto& c : t->components) {
      for (int k = 0; k < 8; ++k) {
        if (!names[k].empty() && c.name == names[k]) off[k] = static_cast<std::int16_t>(o);
      }
      o += cell_count(c.type);
    }
  }

  /// PTP/LIN/CIRC and their _REL and KSS 8 spline forms: MOVE with the evaluated target.
  /// `segment_approx` replaces the statement's own criterion inside a SPLINE block.
  void motion_stmt(const ast::MotionStmt* m, ast::Approx segment_approx, bool in_spline) {
    using MK = ast::MotionKind;
    MotionOp op;
    switch (m->motion) {
      case MK::Ptp:
      case MK::PtpRel:
      case MK::Sptp:
      case MK::SptpRel:
        op.kind = 0;
        break;
      case MK::Lin:
      case MK::LinRel:
      case MK::Slin:
      case MK::SlinRel:
      case MK::Spl:
        op.kind = 1;
        break;
      default:
        op.kind = 2;
        break;
    }
    op.relative = m->motion == MK::PtpRel || m->motion == MK::LinRel || m->motion == MK::CircRel ||
                  m->motion == MK::SptpRel || m->motion == MK::SlinRel || m->motion == MK::ScircRel;
    op.spline = !(m->motion == MK::Ptp || m->motion == MK::Lin || m->motion == MK::Circ ||
                  m->motion == MK::PtpRel || m->motion == MK::LinRel || m->motion == MK::CircRel);
    if (const auto* rf = ast::dyn_cast<ast::EnumLit>(m->rel_frame)) {
      op.relative_tool = rf->name.upper == "TOOL";
    }
    ast::Approx ap = in_spline ? segment_approx : m->approx;
    // motion::Approx: kNone, kPtp, kDis, kOri, kVel (C_SPL approximates like C_DIS)
    switch (ap) {
      case ast::Approx::None:
        op.approx = 0;
        break;
      case ast::Approx::CPtp:
        op.approx = 1;
        break;
      case ast::Approx::CDis:
      case ast::Approx::CSpl:
        op.approx = 2;
        break;
      case ast::Approx::COri:
        op.approx = 3;
        break;
      case ast::Approx::CVel:
        op.approx = 4;
        break;
    }
    // PTP ... C_PTP C_DIS|C_ORI|C_VEL (manual 3.5.4): the criterion for entering a following
    // CP block goes into bits 4..7 (motion helper; MotionLink::move decodes it).
    if (!in_spline && op.kind == 0 && m->approx == ast::Approx::CPtp) {
      const ast::Approx e = m->approx2;
      const unsigned code = e == ast::Approx::CDis   ? 2u
                            : e == ast::Approx::COri ? 3u
                            : e == ast::Approx::CVel ? 4u
                                                     : 0u;
      op.approx = static_cast<std::uint8_t>(op.approx | (code << 4));
    }
    if (m->target == nullptr || m->target->kind == ast::ExprKind::Placeholder) {
      fail(m->loc, "motion without a taught target point");
    }
    // KSS 8 WITH: the motion variables take the values for this motion only.
    struct Saved {
      Place place;
      Ref copy;
      std::uint32_t cells;
    };
    std::vector<Saved> saved;
    for (const ast::WithAssign& w : m->with) {
      if (w.target == nullptr || w.value == nullptr) continue;
      const Place pl = place(w.target);
      if (pl.indirect) fail(w.loc, "WITH on an indexed motion variable");
      const std::uint32_t n = std::max<std::uint32_t>(1, cell_count(pl.type));
      const Ref keep = temp(n);
      emit(Op::COPY, keep, pl.ref, static_cast<std::int32_t>(n), 0, w.loc);
      assign(pl, w.value, w.loc);
      saved.push_back(Saved{pl, keep, n});
    }
    const Type* tt = type_of(m->target);
    const Operand target = value(m->target);
    motion_offsets(tt, op.target_kind, op.target_off);
    Operand aux{0, 0};
    if (m->aux != nullptr) {
      if (m->aux->kind == ast::ExprKind::Placeholder) fail(m->loc, "untaught auxiliary point");
      const Type* at = type_of(m->aux);
      aux = value(m->aux);
      motion_offsets(at, op.aux_kind, op.aux_off);
      op.has_aux = true;
    }
    Operand ca{0, 0};
    if (m->ca != nullptr) {
      ca = value_as(m->ca, p_.types.real_type());
      op.has_ca = true;
    }
    op.module = code_->module;
    op.line = m->loc.line;
    img_.motions.push_back(std::move(op));
    emit(Op::MOVE, static_cast<std::int32_t>(img_.motions.size() - 1), target.ref, aux.ref, ca.ref,
         m->loc);
    for (const Saved& sv : saved) {
      emit(Op::COPY, sv.place.ref, sv.copy, static_cast<std::int32_t>(sv.cells), 0, m->loc);
    }
  }

  /// SPLINE ... ENDSPLINE: the segments run as LIN/CIRC (PTP_SPLINE: PTP) blocks approximated
  /// into each other with C_DIS; the last one takes the block's criterion.
  void spline_stmt(const ast::SplineStmt* s) {
    std::vector<const ast::MotionStmt*> segs;
    for (const ast::Stmt* seg : s->segments) {
      if (seg == nullptr) continue;
      if (const auto* m = ast::dyn_cast<ast::MotionStmt>(seg)) {
        segs.push_back(m);
      } else {
        fail(seg->loc, "TRIGGER in a SPLINE block (triggers are not part of this version)");
      }
    }
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const bool last = i + 1 == segs.size();
      const ast::Approx ap =
          last ? s->approx : (s->ptp_spline ? ast::Approx::CPtp : ast::Approx::CDis);
      motion_stmt(segs[i], ap, true);
      reset_temps();
    }
  }

  /// The static cell that keys an ANIN/ANOUT channel: the signal's cell on $ANIN/$ANOUT.
  std::optional<std::uint32_t> analog_key(const ast::Expr* signal_expr) {
    const auto* n = ast::dyn_cast<ast::NameRef>(signal_expr);
    const Symbol* s = n ? p_.symbol(n->sema_symbol) : nullptr;
    if (!s || s->kind != SymKind::Signal || s->signal.first == 0) return std::nullopt;
    const char* io = s->signal.io == IoKind::AnIn ? "$ANIN" : "$ANOUT";
    const StaticVar& sv = system_static(io, nullptr);
    return sv.first + s->signal.first - 1;
  }

  /// ANIN ON value = f * SIGNAL +- o; ANOUT ON SIGNAL = f * control +- o [MINIMUM] [MAXIMUM]
  /// (manual 5.5): cyclic assignments, evaluated every tick until OFF. Both stop the advance run.
  void analog_stmt(const ast::AnalogStmt* a) {
    if (a->analog == ast::AnalogKind::Digin) return digin_stmt(a);
    advance_stop(a->loc, true);
    const bool anout = a->analog == ast::AnalogKind::Anout;
    const ast::Expr* signal = anout ? a->target : nullptr;
    if (!anout) {
      // ANIN ON: the signal is the factor's right operand (checked by the front end).
      const ast::Expr* prod = a->value;
      if (const auto* b = ast::dyn_cast<ast::BinaryExpr>(prod);
          b && (b->op == ast::BinaryOp::Add || b->op == ast::BinaryOp::Sub)) {
        prod = b->lhs;
      }
      if (const auto* m = ast::dyn_cast<ast::BinaryExpr>(prod)) signal = m->rhs;
      if (!a->on) signal = a->target;
    }
    const auto key = analog_key(signal);
    if (!key) fail(a->loc, "ANIN/ANOUT on something that is not an analog signal");
    if (!a->on) {
      emit(Op::CYC_ASSIGN, static_cast<std::int32_t>(*key), 0, 1, 0, a->loc);
      return;
    }
    double delay_s = 0;
    if (a->delay != nullptr) {
      // Manual 5.5.1: DELAY=t seconds, + delayed, - set early (a constant).
      const ast::Expr* d = a->delay;
      double sign = 1;
      if (const auto* u = ast::dyn_cast<ast::UnaryExpr>(d); u && u->op == ast::UnaryOp::Neg) {
        sign = -1;
        d = u->operand;
      }
      if (const auto* il = ast::dyn_cast<ast::IntLit>(d)) {
        delay_s = sign * static_cast<double>(il->value);
      } else if (const auto* rl = ast::dyn_cast<ast::RealLit>(d)) {
        delay_s = sign * rl->value;
      } else {
        fail(a->delay->loc, "ANOUT ON ... DELAY with a value that is not a constant");
      }
    }
    img_.cyclic_assigns.push_back({-1, anout, {}});
    img_.cyclic_assigns.back().delay_s = delay_s;
    const std::size_t index = img_.cyclic_assigns.size() - 1;
    deferred_analog_.emplace_back(a, index, code_->module);
    emit(Op::CYC_ASSIGN, static_cast<std::int32_t>(*key), static_cast<std::int32_t>(index), 0, 0,
         a->loc);
  }

  void compile_analog(const ast::AnalogStmt* a, std::size_t index, const std::string& module) {
    Image::CyclicAssign& ca = img_.cyclic_assigns[index];
    ca.code = fragment_or_reason(
        "$ANALOG_" + std::to_string(index + 1), module, false, "ANIN/ANOUT ON", ca.unsupported,
        [&] {
          Operand v = value_as(a->value, p_.types.real_type());
          if (a->minimum != nullptr || a->maximum != nullptr) {
            const Ref bounds = temp(2);
            const Operand lo = a->minimum ? value_as(a->minimum, p_.types.real_type())
                                          : constant(float_bits(-1.0), a->loc);
            const Operand hi = a->maximum ? value_as(a->maximum, p_.types.real_type())
                                          : constant(float_bits(1.0), a->loc);
            emit(Op::MOV, bounds, lo.ref, 0, 0, a->loc);
            emit(Op::MOV, bounds + 1, hi.ref, 0, 0, a->loc);
            const Ref t = temp(1);
            emit(Op::CLAMP_R, t, v.ref, bounds, 0, a->loc);
            v = Operand{t, 1};
          }
          const Place dst = place(a->target);
          const Type* dt = dst.type;
          const Operand conv =
              dt && dt->kind == TypeKind::Int ? convert(v, p_.types.real_type(), dt, a->loc) : v;
          store(dst, conv, a->loc);
          if (a->analog == ast::AnalogKind::Anout) {
            emit(Op::CLIP_R, dst.ref, dst.indirect ? 1 : 0, 0, 0, a->loc);
          }
          stmt_start_ = true;
          emit(Op::RET, 0, 0, 0, 0, a->loc);
        });
  }

  // ---- DIGIN ON / DIGIN OFF (manual 5.6; interrupts/io helper) --------------------------------
  /// The static cell of $DIGIN1..6 named by `e`, or nullopt.
  std::optional<std::uint32_t> digin_key(const ast::Expr* e) {
    const auto* n = ast::dyn_cast<ast::NameRef>(e);
    const Symbol* s = n ? p_.symbol(n->sema_symbol) : nullptr;
    if (!s || s->kind != SymKind::SystemVar) return std::nullopt;
    const std::string_view nm = s->name;
    if (nm.size() != 7 || nm.substr(0, 6) != "$DIGIN" || nm[6] < '1' || nm[6] > '6') {
      return std::nullopt;
    }
    return system_static(s->name, s->type).first;
  }

  /// DIGIN ON value = factor * $DIGINn +- offset / DIGIN OFF $DIGINn: a CYC_ASSIGN keyed by the
  /// $DIGINn cell (the interpreter tells DIGIN from ANIN by that key, Interpreter::digin_assign)
  /// with the assignment compiled like ANIN ON's (compile_analog). The cyclic code reads the
  /// word the latch of the cycle wrote into the cell. Stops the advance run like ANIN ON.
  void digin_stmt(const ast::AnalogStmt* a) {
    advance_stop(a->loc, true);
    const ast::Expr* signal = a->target;
    if (a->on) {
      const ast::Expr* prod = a->value;
      if (const auto* b = ast::dyn_cast<ast::BinaryExpr>(prod);
          b && (b->op == ast::BinaryOp::Add || b->op == ast::BinaryOp::Sub)) {
        prod = b->lhs;
      }
      const auto* m = ast::dyn_cast<ast::BinaryExpr>(prod);
      signal = m ? m->rhs : nullptr;
    }
    const auto key = digin_key(signal);
    if (!key) fail(a->loc, "DIGIN ON/OFF on something that is not $DIGIN1..6");
    if (!a->on) {
      emit(Op::CYC_ASSIGN, static_cast<std::int32_t>(*key), 0, 1, 0, a->loc);
      return;
    }
    img_.cyclic_assigns.push_back({-1, false, {}});
    const std::size_t index = img_.cyclic_assigns.size() - 1;
    deferred_analog_.emplace_back(a, index, code_->module);
    emit(Op::CYC_ASSIGN, static_cast<std::int32_t>(*key), static_cast<std::int32_t>(index), 0, 0,
         a->loc);
  }
  // ---- end of DIGIN ON / DIGIN OFF --------------------------------------------------------------

  void close_loop() {
    for (std::uint32_t pc : loops_.back()) patch(pc, here());
    loops_.pop_back();
  }

  void switch_stmt(const ast::SwitchStmt* s) {
    const Type* st = type_of(s->selector);
    const Operand sel = value(s->selector);
    const Ref keep = temp(1);
    emit(Op::MOV, keep, sel.ref, 0, 0, s->loc);
    const std::uint32_t saved = next_temp_;
    std::vector<std::pair<std::uint32_t, std::size_t>> jumps;  // JT pc -> case index
    std::int64_t default_case = -1;
    for (std::size_t i = 0; i < s->cases.size(); ++i) {
      const ast::SwitchCase& c = s->cases[i];
      if (c.is_default) {
        if (default_case < 0) default_case = static_cast<std::int64_t>(i);
        continue;
      }
      for (const ast::Expr* v : c.values) {
        const Operand cv = value_as(v, st);
        const Ref b = temp(1);
        emit(Op::EQ_I, b, keep, cv.ref, 0, v->loc);
        jumps.emplace_back(emit(Op::JT, 0, b, 0, 0, v->loc), i);
        next_temp_ = saved;
      }
    }
    const std::uint32_t to_default = emit(Op::JMP, 0, 0, 0, 0, s->loc);
    std::vector<std::uint32_t> ends;
    std::vector<std::uint32_t> starts(s->cases.size(), 0);
    for (std::size_t i = 0; i < s->cases.size(); ++i) {
      starts[i] = here();
      stmts(s->cases[i].body);
      next_temp_ = saved;
      ends.push_back(emit(Op::JMP, 0, 0, 0, 0, s->cases[i].loc));
    }
    for (const auto& [pc, i] : jumps) patch(pc, starts[i]);
    const std::uint32_t end = here();
    patch(to_default, default_case >= 0 ? starts[static_cast<std::size_t>(default_case)] : end);
    for (std::uint32_t pc : ends) patch(pc, end);
  }

  void for_stmt(const ast::ForStmt* f) {
    const Symbol* v = p_.symbol(f->sema_symbol);
    if (v == nullptr) fail(f->loc, "loop variable not resolved");
    const Place var = symbol_place(v, f->loc);
    const Type* it = p_.types.int_type();
    assign_value(var, value_as(f->from, it), it, f->loc);
    // The end value and the step are evaluated once, before the first run.
    const Ref end = temp(1);
    emit(Op::MOV, end, value_as(f->to, it).ref, 0, 0, f->to->loc);
    const Ref step = temp(1);
    std::int32_t sign = 1;
    if (f->step) {
      emit(Op::MOV, step, value_as(f->step, it).ref, 0, 0, f->step->loc);
      if (const auto* lit = ast::dyn_cast<ast::IntLit>(f->step)) {
        sign = lit->value < 0 ? -1 : 1;
      } else if (const auto* u = ast::dyn_cast<ast::UnaryExpr>(f->step)) {
        sign = u->op == ast::UnaryOp::Neg ? -1 : 1;
      }
    } else {
      emit(Op::CONST, step, 1, 0, 0, f->loc);
    }
    const std::uint32_t saved_base = temp_base_;
    temp_base_ = next_temp_;  // keep end and step alive through the body
    const std::uint32_t top = here();
    const Operand cur = load(var, f->loc);
    const std::uint32_t check = emit(Op::FOR_CHECK, 0, cur.ref, end, sign, f->loc);
    const std::uint32_t body = here();
    reset_temps();
    loops_.emplace_back();
    stmts(f->body);
    stmt_start_ = true;
    if (!var.indirect) {
      // Step, test and jump back in one instruction.
      emit(Op::FOR_NEXT, static_cast<std::int32_t>(body), var.ref, end, step, f->loc);
    } else {
      const Operand now = load(var, f->loc);
      const Ref next = temp(1);
      emit(Op::ADD_I, next, now.ref, step, 0, f->loc);
      store(var, Operand{next, 1}, f->loc);
      emit(Op::JMP, static_cast<std::int32_t>(top), 0, 0, 0, f->loc);
    }
    patch(check, here());
    close_loop();
    temp_base_ = saved_base;
  }

  // ---- places -------------------------------------------------------------------------------

  struct Local {
    std::uint32_t cell = 0;
    bool by_ref = false;
    std::int32_t shape = -1;  ///< open-array parameter: frame cell of its shape (see Place)
  };

  /// A SIGNAL over several $IN/$OUT bits (an INT): its first bit cell and width.
  struct SignalGroup {
    Ref first;
    std::uint32_t width;
  };
  std::optional<SignalGroup> signal_group(const ast::Expr* e) {
    const auto* n = ast::dyn_cast<ast::NameRef>(e);
    const Symbol* s = n ? p_.symbol(n->sema_symbol) : nullptr;
    if (!s || s->kind != SymKind::Signal || s->signal.first == 0 || s->signal.width() < 2 ||
        (s->signal.io != IoKind::In && s->signal.io != IoKind::Out)) {
      return std::nullopt;
    }
    advance_stop(e->loc, false);
    const StaticVar& sv = system_static(s->signal.io == IoKind::In ? "$IN" : "$OUT", nullptr);
    return SignalGroup{static_ref(sv.first + s->signal.first - 1), s->signal.width()};
  }

  Place symbol_place(const Symbol* s, SourceLoc loc) {
    // Manual Table 6: I/O and main-run system variables, signals and imported variables stop
    // the advance run when a robot program accesses them.
    if ((s->kind == SymKind::SystemVar && s->advance_stop) || s->kind == SymKind::Signal ||
        s->kind == SymKind::Import) {
      advance_stop(loc, false);
    }
    if (s->kind == SymKind::Import && s->import_target) s = s->import_target;
    if (auto it = local_.find(s->id); it != local_.end()) {
      if (it->second.by_ref) {
        return Place{true, static_cast<Ref>(it->second.cell), s->type, it->second.shape};
      }
      return Place{false, static_cast<Ref>(it->second.cell), s->type};
    }
    if (auto it = sym_static_.find(s->id); it != sym_static_.end()) {
      return Place{false, static_ref(img_.statics[it->second].first), s->type};
    }
    if (s->kind == SymKind::SystemVar) {
      const StaticVar& sv = system_static(s->name, s->type);
      // A static read of $DIGIN1..6: the strobe latches one coherent word first (digin plugin).
      if (const std::string_view n = s->name;
          n.size() == 7 && n.substr(0, 6) == "$DIGIN" && n[6] >= '1' && n[6] <= '6') {
        emit(Op::DIGIN_READ, n[6] - '0', static_ref(sv.first), 0, 0, loc);
      }
      return Place{false, static_ref(sv.first), s->type};
    }
    if (s->kind == SymKind::Signal) {
      const char* io = nullptr;
      switch (s->signal.io) {
        case IoKind::In:
          io = "$IN";
          break;
        case IoKind::Out:
          io = "$OUT";
          break;
        case IoKind::AnIn:
          io = "$ANIN";
          break;
        case IoKind::AnOut:
          io = "$ANOUT";
          break;
        default:
          break;
      }
      if (io && s->signal.first != 0 && s->signal.width() == 1) {
        const StaticVar& sv = system_static(io, nullptr);
        return Place{false, static_ref(sv.first + s->signal.first - 1), s->type};
      }
      fail(loc, "SIGNAL " + std::string(s->name) + " ($DIGIN, $OUT_C, analog groups)");
    }
    fail(loc, "variable " + std::string(s->name) + " has no storage");
  }

  Place place(const ast::Expr* e) {
    switch (e->kind) {
      case ast::ExprKind::NameRef: {
        const auto* n = ast::dyn_cast<ast::NameRef>(e);
        const Symbol* s = p_.symbol(n->sema_symbol);
        if (s == nullptr) fail(e->loc, "name not resolved");
        return symbol_place(s, e->loc);
      }
      case ast::ExprKind::Member: {
        const auto* m = ast::dyn_cast<ast::MemberExpr>(e);
        Place base = place(m->base);
        const Type* bt = base.type;
        if (bt == nullptr || bt->kind != TypeKind::Struc) fail(e->loc, "member of a non-structure");
        std::uint32_t off = 0;
        const Type* ct = nullptr;
        for (const auto& c : bt->components) {
          if (c.name == m->member.upper) {
            ct = c.type;
            break;
          }
          off += cell_count(c.type);
        }
        if (ct == nullptr) fail(e->loc, "no component " + std::string(m->member.upper));
        return offset_place(base, off, ct, e->loc);
      }
      case ast::ExprKind::Index: {
        const auto* ix = ast::dyn_cast<ast::IndexExpr>(e);
        Place base = place(ix->base);
        const Type* at = base.type;
        if (at == nullptr || !at->is_array()) fail(e->loc, "index of a non-array");
        // `S[]` (or `A[,]`): the whole array.
        if (std::all_of(ix->indices.begin(), ix->indices.end(),
                        [](const ast::Expr* x) { return x == nullptr; })) {
          return base;
        }
        for (const ast::Expr* x : ix->indices) {
          if (x == nullptr) fail(e->loc, "partly empty index");
        }
        const std::uint32_t elem = cell_count(at->elem);
        // Constant indices on a direct place fold to a direct place.
        bool all_const = !base.indirect;
        std::uint32_t off = 0;
        std::uint32_t stride = elem;
        std::vector<std::uint32_t> strides(at->ndims);
        for (int d = at->ndims - 1; d >= 0; --d) {
          strides[static_cast<std::size_t>(d)] = stride;
          stride *= at->dims[d];
        }
        for (std::size_t d = 0; d < ix->indices.size() && d < at->ndims; ++d) {
          const auto* lit = ast::dyn_cast<ast::IntLit>(ix->indices[d]);
          if (!lit || at->dims[d] == 0 || lit->value < 1 || lit->value > at->dims[d]) {
            all_const = false;
            break;
          }
          off += static_cast<std::uint32_t>(lit->value - 1) * strides[d];
        }
        if (all_const) return Place{false, ref_add(base.ref, off), at->elem};
        // A variable's own cells: the first dimension indexes the cell reference directly.
        const bool direct = !base.indirect;
        Ref addr = direct ? base.ref : address_of(base, e->loc);
        for (std::size_t d = 0; d < ix->indices.size() && d < at->ndims; ++d) {
          const Operand iv = value_as(ix->indices[d], p_.types.int_type());
          const auto dim = static_cast<std::int32_t>(code_->dims.size());
          // An open array's count and stride come from the caller (its shape cells).
          code_->dims.push_back(
              base.shape >= 0 ? DimInfo{0, 0,
                                        static_cast<std::uint32_t>(
                                            base.shape + 2 * static_cast<std::int32_t>(d) + 1)}
                              : DimInfo{at->dims[d], strides[d]});
          const Ref next = temp(1);
          emit(d == 0 && direct ? Op::INDEX_CELL : Op::INDEX, next, addr, iv.ref, dim,
               ix->indices[d]->loc);
          addr = next;
        }
        return Place{true, addr, at->elem};
      }
      default:
        fail(e->loc, "expression is not assignable");
    }
  }

  Place offset_place(const Place& base, std::uint32_t off, const Type* t, SourceLoc loc) {
    if (!base.indirect) return Place{false, ref_add(base.ref, off), t};
    if (off == 0) return Place{true, base.ref, t};
    const Ref a = temp(1);
    emit(Op::ADDR_ADD, a, base.ref, static_cast<std::int32_t>(off), 0, loc);
    return Place{true, a, t};
  }

  /// A register holding the absolute address of a place.
  Ref address_of(const Place& pl, SourceLoc loc) {
    if (pl.indirect) return pl.ref;
    const Ref a = temp(1);
    emit(Op::LEA, a, pl.ref, 0, 0, loc);
    return a;
  }

  Operand load(const Place& pl, SourceLoc loc) {
    const std::uint32_t n = std::max<std::uint32_t>(1, cell_count(pl.type));
    if (!pl.indirect) return Operand{pl.ref, n};
    const Ref t = temp(n);
    // `index[.cell] t,b,c,d; loada x,t,1` becomes `load.cell/load.index x,b,c,d`: the address
    // temporary of a place made for this one load is dead afterwards.
    const std::size_t size = code_->instrs.size();
    if (n == 1 && size > 0 && barrier_ < size) {
      Instr& last = code_->instrs[size - 1];
      if (last.a == pl.ref && (last.op == Op::INDEX_CELL || last.op == Op::INDEX)) {
        last.op = last.op == Op::INDEX_CELL ? Op::LOAD_CELL : Op::LOAD_INDEX;
        last.a = t;
        return Operand{t, n};
      }
    }
    emit(Op::LOADA, t, pl.ref, static_cast<std::int32_t>(n), 0, loc);
    return Operand{t, n};
  }

  void store(const Place& pl, Operand v, SourceLoc loc) {
    if (pl.indirect) {
      // A scalar stored through an address checks the value's validity like MOV does (d = 1):
      // `A[I] = $DIGIN3` with an invalid value stops with 9001 instead of copying it.
      const bool scalar = v.cells == 1 && is_scalar(pl.type);
      if (scalar && fuse_store(pl.ref, v.ref)) return;
      emit(Op::STOREA, pl.ref, v.ref, static_cast<std::int32_t>(v.cells), scalar ? 1 : 0, loc);
    } else if (v.cells == 1) {
      if (!fuse_into(pl.ref, v.ref)) emit(Op::MOV, pl.ref, v.ref, 0, 0, loc);
    } else if (v.ref != pl.ref) {
      emit(Op::COPY, pl.ref, v.ref, static_cast<std::int32_t>(v.cells), 0, loc);
    }
  }

  // ---- assignment ---------------------------------------------------------------------------

  void assign(const Place& dst, const ast::Expr* e, SourceLoc loc) {
    const Type* dt = dst.type;
    if (dt == nullptr) fail(loc, "assignment target not typed");
    if (const auto* agg = ast::dyn_cast<ast::AggregateExpr>(e);
        agg && dt->kind == TypeKind::Struc) {
      assign_aggregate(dst, agg, dt->geometric, loc);
      return;
    }
    const Type* st = type_of(e);
    if (dt->is_char_array() && (st->kind == TypeKind::String || st->is_char_array())) {
      if (dst.shape >= 0 || is_open_array(st)) {
        assign_string_dyn(dst, e, st, loc);
      } else {
        assign_string(dst, value(e), st, loc);
      }
      return;
    }
    // The copy reads the value: an invalid source is reported at the expression, not the target.
    assign_value(dst, value(e), st, e->loc);
  }

  /// Converts and stores a value of type `st`.
  void assign_value(const Place& dst, Operand v, const Type* st, SourceLoc loc) {
    const Type* dt = dst.type;
    if (dt->kind == TypeKind::Struc && st->kind == TypeKind::Struc && dt != st) {
      // Geometric conversions (FRAME/POS/E6POS, AXIS/E6AXIS): components of the same name.
      std::uint32_t doff = 0;
      for (const auto& dc : dt->components) {
        std::uint32_t soff = 0;
        for (const auto& sc : st->components) {
          if (sc.name == dc.name) {
            const Place part = offset_place(dst, doff, dc.type, loc);
            assign_value(part, Operand{ref_add(v.ref, soff), cell_count(sc.type)}, sc.type, loc);
            break;
          }
          soff += cell_count(sc.type);
        }
        doff += cell_count(dc.type);
      }
      return;
    }
    store(dst, convert(v, st, dt, loc), loc);
  }

  /// CHAR arrays: the characters of the source, the rest of the target becomes invalid (the
  /// manual's string assignment: a shorter string ends the text).
  /// Cells of an array place into a new temporary: declared, or count * stride of an open-array
  /// parameter's first dimension.
  Ref array_cells(const Place& pl, std::uint32_t declared, SourceLoc loc) {
    const Ref n = temp(1);
    if (pl.shape >= 0) {
      emit(Op::MUL_I, n, static_cast<Ref>(pl.shape), static_cast<Ref>(pl.shape) + 1, 0, loc);
    } else {
      emit(Op::CONST, n, static_cast<std::int32_t>(declared), 0, 0, loc);
    }
    return n;
  }

  /// A CHAR array assignment where the target or the source is an open-array parameter: the
  /// lengths are known at run time only (str.set; the same rules as assign_string).
  void assign_string_dyn(const Place& dst, const ast::Expr* e, const Type* st, SourceLoc loc) {
    const Ref da = address_of(dst, loc);
    const Ref dn = array_cells(dst, cell_count(dst.type), loc);
    Ref sa = 0, sn = 0;
    if (is_place(e)) {
      const Place sp = place(e);
      sa = address_of(sp, e->loc);
      sn = array_cells(sp, cell_count(st), e->loc);
    } else {
      const Operand v = value(e);
      sa = address_of(Place{false, v.ref, st}, e->loc);
      sn = array_cells(Place{}, st->kind == TypeKind::String ? st->length : v.cells, e->loc);
    }
    emit(Op::STR_SET, da, sa, sn, dn, loc);
  }

  void assign_string(const Place& dst, Operand v, const Type* st, SourceLoc loc) {
    const std::uint32_t cap = cell_count(dst.type);
    const std::uint32_t n = st->kind == TypeKind::String ? st->length : cell_count(st);
    const std::uint32_t copy = std::min(cap, n);
    if (n > cap && cap > 0 && st->kind != TypeKind::String) {
      // A longer CHAR array (literals are checked by the checker, 8450): its current text must
      // fit, else 9010 at run time.
      emit(Op::STR_FITS, ref_add(v.ref, cap), 0, 0, 0, loc);
    }
    if (copy > 0) {
      if (dst.indirect) {
        emit(Op::STOREA, dst.ref, v.ref, static_cast<std::int32_t>(copy), 0, loc);
      } else {
        emit(copy == 1 ? Op::MOV : Op::COPY, dst.ref, v.ref, static_cast<std::int32_t>(copy), 0,
             loc);
      }
    }
    if (copy < cap) {
      const Place rest = offset_place(dst, copy, nullptr, loc);
      if (rest.indirect) {
        const Ref t = temp(cap - copy);
        emit(Op::INVALIDATE, t, static_cast<std::int32_t>(cap - copy), 0, 0, loc);
        emit(Op::STOREA, rest.ref, t, static_cast<std::int32_t>(cap - copy), 0, loc);
      } else {
        emit(Op::INVALIDATE, rest.ref, static_cast<std::int32_t>(cap - copy), 0, 0, loc);
      }
    }
  }

  /// `{X 1, Y 2}` into a structure: given components are assigned; missing components keep
  /// their value for the geometric types and become invalid for every other structure.
  void assign_aggregate(const Place& dst, const ast::AggregateExpr* agg, bool keep_missing,
                        SourceLoc loc) {
    const Type* dt = dst.type;
    std::uint32_t off = 0;
    for (const auto& comp : dt->components) {
      const ast::AggregateField* field = nullptr;
      for (const auto& f : agg->fields) {
        if (f.name.upper == comp.name) field = &f;
      }
      const Place part = offset_place(dst, off, comp.type, loc);
      if (field && field->value) {
        assign(part, field->value, field->value->loc);
      } else if (!keep_missing) {
        const std::uint32_t n = cell_count(comp.type);
        if (part.indirect) {
          const Ref t = temp(n);
          emit(Op::INVALIDATE, t, static_cast<std::int32_t>(n), 0, 0, loc);
          emit(Op::STOREA, part.ref, t, static_cast<std::int32_t>(n), 0, loc);
        } else {
          emit(Op::INVALIDATE, part.ref, static_cast<std::int32_t>(n), 0, 0, loc);
        }
      }
      off += cell_count(comp.type);
    }
  }

  // ---- expressions --------------------------------------------------------------------------

  Operand convert(Operand v, const Type* from, const Type* to, SourceLoc loc) {
    if (from == to || to == nullptr || from == nullptr) return v;
    // INT, and a CHAR compared with a REAL (its code, manual 2.3.1.3), become REAL.
    if ((from->kind == TypeKind::Int || from->kind == TypeKind::Char ||
         (from->kind == TypeKind::String && from->length == 1)) &&
        to->kind == TypeKind::Real) {
      const Ref t = temp(1);
      emit(Op::I2R, t, v.ref, 0, 0, loc);
      return Operand{t, 1};
    }
    if (from->kind == TypeKind::Real && to->kind == TypeKind::Int) {
      const Ref t = temp(1);
      emit(Op::R2I, t, v.ref, 0, 0, loc);
      return Operand{t, 1};
    }
    if (to->kind == TypeKind::Char && from->kind == TypeKind::String) {
      return Operand{v.ref, 1};
    }
    if (to->kind == TypeKind::Struc && from->kind == TypeKind::Struc) {
      const Ref t = temp(cell_count(to));
      emit(Op::INVALIDATE, t, static_cast<std::int32_t>(cell_count(to)), 0, 0, loc);
      assign_value(Place{false, t, to}, v, from, loc);
      return Operand{t, cell_count(to)};
    }
    return v;
  }

  Operand value_as(const ast::Expr* e, const Type* to) {
    if (const auto* agg = ast::dyn_cast<ast::AggregateExpr>(e);
        agg && to->kind == TypeKind::Struc) {
      const Ref t = temp(cell_count(to));
      emit(Op::INVALIDATE, t, static_cast<std::int32_t>(cell_count(to)), 0, 0, e->loc);
      assign_aggregate(Place{false, t, to}, agg, false, e->loc);
      return Operand{t, cell_count(to)};
    }
    return convert(value(e), type_of(e), to, e->loc);
  }

  Operand bool_value(const ast::Expr* e) { return value(e); }

  /// A literal: one static cell per distinct value, set at load (no instruction at run time).
  /// Nothing writes through these references: literals are never places or OUT arguments.
  Operand constant(std::int32_t bits, SourceLoc loc) {
    (void)loc;
    auto it = const_static_.find(bits);
    if (it == const_static_.end()) {
      const StaticVar& sv =
          img_.statics[add_static(nullptr, "", "", p_.types.int_type(), false, false)];
      img_.const_cells.push_back(sv.first);
      img_.const_cells.push_back(static_cast<std::uint32_t>(bits));
      it = const_static_.emplace(bits, static_ref(sv.first)).first;
    }
    return Operand{it->second, 1};
  }

  Operand value(const ast::Expr* e) {
    using K = ast::ExprKind;
    const SourceLoc loc = e->loc;
    switch (e->kind) {
      case K::IntLit: {
        const auto v = ast::dyn_cast<ast::IntLit>(e)->value;
        return constant(static_cast<std::int32_t>(static_cast<std::uint32_t>(v)), loc);
      }
      case K::RealLit:
        return constant(float_bits(ast::dyn_cast<ast::RealLit>(e)->value), loc);
      case K::BoolLit:
        return constant(ast::dyn_cast<ast::BoolLit>(e)->value ? 1 : 0, loc);
      case K::CharLit:
        return constant(ast::dyn_cast<ast::CharLit>(e)->value, loc);
      case K::StringLit: {
        const std::string_view s = ast::dyn_cast<ast::StringLit>(e)->value;
        // String constants live in the statics, one cell per character.
        const StaticVar& sv = img_.statics[add_static(nullptr, "", "", type_of(e), false, false)];
        for (std::size_t i = 0; i < s.size(); ++i) {
          img_.const_cells.push_back(sv.first + static_cast<std::uint32_t>(i));
          img_.const_cells.push_back(static_cast<unsigned char>(s[i]));
        }
        if (s.empty()) return Operand{static_ref(sv.first), 0};
        return Operand{static_ref(sv.first), static_cast<std::uint32_t>(s.size())};
      }
      case K::EnumLit: {
        const auto* en = ast::dyn_cast<ast::EnumLit>(e);
        const Type* t = type_of(e);
        const Name n = const_cast<Interner&>(p_.names).find(en->name.upper);
        const int idx = t->enum_index(n);
        if (idx < 0) fail(loc, "enum value #" + std::string(en->name.upper));
        return constant(idx + 1, loc);
      }
      case K::NameRef: {
        const auto* n = ast::dyn_cast<ast::NameRef>(e);
        const Symbol* s = p_.symbol(n->sema_symbol);
        if (s == nullptr) fail(loc, "name not resolved");
        if (const auto group = signal_group(e)) {
          const Ref t = temp(1);
          emit(Op::SIG_GET, t, group->first, static_cast<std::int32_t>(group->width), 0, loc);
          return Operand{t, 1};
        }
        return load(symbol_place(s, loc), loc);
      }
      case K::Index:
      case K::Member:
        return load(place(e), loc);
      case K::Call: {
        const auto* c = ast::dyn_cast<ast::CallExpr>(e);
        return call(c->callee, c->sema_symbol, c->args, loc, type_of(e));
      }
      case K::Unary:
        return unary(ast::dyn_cast<ast::UnaryExpr>(e));
      case K::Binary:
        return binary(ast::dyn_cast<ast::BinaryExpr>(e));
      case K::Aggregate:
        return value_as(e, type_of(e));
      case K::Placeholder:
      case K::Error:
        fail(loc, "untaught point or erroneous expression");
    }
    fail(loc, "expression");
  }

  Operand unary(const ast::UnaryExpr* u) {
    const Type* t = type_of(u);
    const Operand v = value_as(u->operand, t->kind == TypeKind::Real ? t : type_of(u->operand));
    const Ref r = temp(1);
    switch (u->op) {
      case ast::UnaryOp::Plus:
        return v;
      case ast::UnaryOp::Neg:
        emit(t->kind == TypeKind::Real ? Op::NEG_R : Op::NEG_I, r, v.ref, 0, 0, u->loc);
        break;
      case ast::UnaryOp::Not:
        emit(Op::NOT, r, v.ref, 0, 0, u->loc);
        break;
      case ast::UnaryOp::BNot:
        emit(Op::B_NOT, r, v.ref, 0, 0, u->loc);
        break;
    }
    return Operand{r, 1};
  }

  Operand binary(const ast::BinaryExpr* b) {
    using B = ast::BinaryOp;
    const Type* lt = type_of(b->lhs);
    const Type* rt = type_of(b->rhs);
    const SourceLoc loc = b->op_loc.valid() ? b->op_loc : b->loc;
    if (b->op == B::Geo) {
      const Operand l = value(b->lhs);
      const Operand r = value(b->rhs);
      const Type* res = type_of(b);
      const Ref t = temp(cell_count(res));
      // Geometric operator: a builtin on (FRAME-like, FRAME-like) -> type of the right operand.
      const Ref args = temp(4);
      emit(Op::LEA, args, l.ref, 0, 0, loc);
      emit(Op::CONST, args + 1, static_cast<std::int32_t>(lt->geo_group == 1 ? lt->id : 0), 0, 0,
           loc);
      emit(Op::LEA, args + 2, r.ref, 0, 0, loc);
      emit(Op::CONST, args + 3, static_cast<std::int32_t>(rt->id), 0, 0, loc);
      emit(Op::CALL_BUILTIN, static_cast<std::int32_t>(BuiltinId::GeoOp), args, t, 4, loc);
      return Operand{t, cell_count(res)};
    }
    const bool real = lt->kind == TypeKind::Real || rt->kind == TypeKind::Real;
    const bool arith = b->op == B::Add || b->op == B::Sub || b->op == B::Mul || b->op == B::Div;
    const bool cmp = b->op == B::Eq || b->op == B::Ne || b->op == B::Lt || b->op == B::Le ||
                     b->op == B::Gt || b->op == B::Ge;
    Operand l, r;
    if ((arith || cmp) && real) {
      l = value_as(b->lhs, p_.types.real_type());
      r = value_as(b->rhs, p_.types.real_type());
    } else {
      l = value(b->lhs);
      r = value(b->rhs);
    }
    const Ref t = temp(1);
    Op op = Op::ADD_I;
    switch (b->op) {
      case B::Add:
        op = real ? Op::ADD_R : Op::ADD_I;
        break;
      case B::Sub:
        op = real ? Op::SUB_R : Op::SUB_I;
        break;
      case B::Mul:
        op = real ? Op::MUL_R : Op::MUL_I;
        break;
      case B::Div:
        op = real ? Op::DIV_R : Op::DIV_I;
        break;
      case B::Eq:
        op = real ? Op::EQ_R : Op::EQ_I;
        break;
      case B::Ne:
        op = real ? Op::NE_R : Op::NE_I;
        break;
      case B::Lt:
        op = real ? Op::LT_R : Op::LT_I;
        break;
      case B::Le:
        op = real ? Op::LE_R : Op::LE_I;
        break;
      case B::Gt:
        op = real ? Op::GT_R : Op::GT_I;
        break;
      case B::Ge:
        op = real ? Op::GE_R : Op::GE_I;
        break;
      case B::And:
        op = Op::AND;
        break;
      case B::Or:
        op = Op::OR;
        break;
      case B::Exor:
        op = Op::EXOR;
        break;
      case B::BAnd:
        op = Op::B_AND;
        break;
      case B::BOr:
        op = Op::B_OR;
        break;
      case B::BExor:
        op = Op::B_EXOR;
        break;
      case B::Geo:
        break;
    }
    emit(op, t, l.ref, r.ref, 0, loc);
    return Operand{t, 1};
  }

  // ---- calls --------------------------------------------------------------------------------

  static bool is_place(const ast::Expr* e) {
    return e->kind == ast::ExprKind::NameRef || e->kind == ast::ExprKind::Index ||
           e->kind == ast::ExprKind::Member;
  }

  /// The shape cells of an open-array argument (count and stride per dimension of the
  /// parameter): passed on from an open-array parameter, from the argument's declared type, or
  /// (no place) `count` elements of one dimension.
  void push_shape(std::vector<std::pair<Operand, bool>>& parts, const Type* param_type,
                  const Place* arg, std::uint32_t count, SourceLoc loc) {
    const std::uint32_t nd = param_type->ndims;
    if (arg != nullptr && arg->shape >= 0) {
      for (std::uint32_t k = 0; k < 2 * nd; ++k) {
        parts.emplace_back(Operand{static_cast<Ref>(arg->shape) + static_cast<Ref>(k), 1}, false);
      }
      return;
    }
    const Type* at = arg != nullptr ? arg->type : nullptr;
    std::vector<std::uint32_t> counts(nd, 0), strides(nd, 0);
    std::uint32_t stride = std::max<std::uint32_t>(1, cell_count(param_type->elem));
    for (int d = static_cast<int>(nd) - 1; d >= 0; --d) {
      const auto k = static_cast<std::size_t>(d);
      counts[k] = at != nullptr && at->is_array() && static_cast<std::uint32_t>(d) < at->ndims
                      ? at->dims[d]
                      : (d == 0 ? count : 1);
      strides[k] = stride;
      stride *= std::max<std::uint32_t>(1, counts[k]);
    }
    for (std::uint32_t k = 0; k < nd; ++k) {
      parts.emplace_back(constant(static_cast<std::int32_t>(counts[k]), loc), false);
      parts.emplace_back(constant(static_cast<std::int32_t>(strides[k]), loc), false);
    }
  }

  Operand call(const ast::Name& callee, std::uint32_t sym_id, std::span<ast::Expr* const> args,
               SourceLoc loc, const Type* result_type) {
    const Symbol* s = p_.symbol(sym_id);
    if (s == nullptr || s->routine >= p_.routines.size()) {
      fail(loc, "call of " + std::string(callee.upper) + " not resolved");
    }
    const RoutineInfo* r = &p_.routines[s->routine];
    if (r->prototype && r->impl) r = r->impl;
    if (r->builtin == BuiltinKind::Host) return call_host(*r, args, loc, result_type);
    if (r->builtin != BuiltinKind::None) return call_builtin(*r, args, loc, result_type);
    const std::int32_t code = img_.routine_code[r->id];
    const std::uint32_t result_cells = r->function ? cell_count(r->return_type) : 0;
    const Ref result = result_cells ? temp(result_cells) : 0;
    // Arguments are built at the top of the frame, where the callee's frame will begin.
    std::uint32_t argcells = 0;
    std::vector<Operand> vals;
    for (const Param& prm : r->params) argcells += param_cells(prm, cell_count(prm.type));
    // Evaluate into temporaries first (evaluation may itself use temporaries), then move.
    std::vector<std::pair<Operand, bool>> parts;
    std::vector<std::size_t> omitted;  // parts without a value (copied with their validity)
    for (std::size_t i = 0; i < r->params.size(); ++i) {
      const Param& prm = r->params[i];
      const bool by_ref = prm.mode == ParamMode::Out || (prm.type && prm.type->is_array());
      if (i >= args.size() || args[i] == nullptr) {
        // An omitted (optional trailing) argument arrives without a value: invalid cells, or
        // the address of one invalid cell for a parameter by reference (StrLen gives 0).
        if (r->module >= p_.modules.size() || p_.modules[r->module].name != "MSGLIB") {
          fail(loc, "omitted argument " + std::to_string(i + 1));
        }
        const std::uint32_t n = by_ref ? 1 : std::max<std::uint32_t>(1, cell_count(prm.type));
        const Ref t = temp(n);
        emit(Op::INVALIDATE, t, static_cast<std::int32_t>(n), 0, 0, loc);
        if (by_ref) {
          parts.emplace_back(Operand{address_of(Place{false, t, prm.type}, loc), 1}, true);
          // An open array without elements (index 1 is outside 1..0).
          if (is_open_array(prm.type)) push_shape(parts, prm.type, nullptr, 0, loc);
        } else {
          parts.emplace_back(Operand{t, n}, false);
          omitted.push_back(parts.size() - 1);
        }
        continue;
      }
      if (by_ref && !is_place(args[i])) {
        // A literal or expression for an array parameter (MsgNotify("text")): its value in
        // temporary cells, passed by address.
        // One invalid cell after the value ends it for a callee that passes it on as an open
        // array.
        const Operand v = value(args[i]);
        const Ref t = temp(v.cells + 1);
        if (v.cells > 0) {
          emit(v.cells == 1 ? Op::MOV : Op::COPY, t, v.ref, static_cast<std::int32_t>(v.cells), 0,
               args[i]->loc);
        }
        emit(Op::INVALIDATE, t + static_cast<Ref>(v.cells), 1, 0, 0, args[i]->loc);
        parts.emplace_back(Operand{address_of(Place{false, t, type_of(args[i])}, args[i]->loc), 1},
                           true);
        if (is_open_array(prm.type)) {
          push_shape(parts, prm.type, nullptr,
                     v.cells / std::max<std::uint32_t>(1, cell_count(prm.type->elem)), loc);
        }
        continue;
      }
      if (by_ref) {
        const Place pl = place(args[i]);
        parts.emplace_back(Operand{address_of(pl, args[i]->loc), 1}, true);
        if (is_open_array(prm.type)) push_shape(parts, prm.type, &pl, 0, args[i]->loc);
      } else {
        parts.emplace_back(value_as(args[i], prm.type), false);
      }
    }
    const Ref base = temp(argcells);
    std::uint32_t off = 0;
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const Operand& v = parts[k].first;
      const bool invalid = std::find(omitted.begin(), omitted.end(), k) != omitted.end();
      // The last argument's value may be computed straight into its place.
      const bool direct = k + 1 == parts.size() && v.cells == 1 && !invalid && !parts[k].second &&
                          fuse_into(base + static_cast<Ref>(off), v.ref);
      if (!direct) {
        emit(v.cells == 1 && !invalid ? Op::MOV : Op::COPY, base + static_cast<Ref>(off), v.ref,
             static_cast<std::int32_t>(v.cells), 0, loc);
      }
      off += v.cells;
    }
    if (code < 0) {
      fail(loc, "call of " + std::string(r->name) + " (no body)");
    } else {
      // d = 1: a scalar result, checked by the callee's RETURN (see fuse_into).
      emit(Op::CALL, code, base, result, result_cells == 1 && is_scalar(r->return_type) ? 1 : 0,
           loc);
    }
    // The callee's frame starts at `base`; nothing above it may be live across the call.
    max_cells_ = std::max(max_cells_, static_cast<std::uint32_t>(base) + argcells);
    return Operand{result, result_cells};
  }

  static bool host_kind(const Type* t, HostValue::Kind& k) {
    if (t == nullptr) return false;
    switch (t->kind) {
      case TypeKind::Int:
        k = HostValue::Kind::Int;
        return true;
      case TypeKind::Real:
        k = HostValue::Kind::Real;
        return true;
      case TypeKind::Bool:
        k = HostValue::Kind::Bool;
        return true;
      case TypeKind::Char:
        k = HostValue::Kind::Char;
        return true;
      default:
        if (t->is_char_array()) {
          k = HostValue::Kind::String;
          return true;
        }
        return false;
    }
  }

  /// A builtin's or host function's argument passed by address: the place itself, or the value
  /// in temporaries; with its cell count.
  /// An argument of a builtin or host function: its value, or an address with its cell count
  /// (n >= 0, or in the frame cell n_cell for an open-array parameter passed on).
  struct CallArg {
    Operand v;
    std::int32_t n = -1;
    Ref n_cell = -1;
  };
  CallArg arg_by_address(const ast::Expr* a) {
    const Type* at = type_of(a);
    if (is_place(a)) {
      const Place pl = place(a);
      const Operand addr{address_of(pl, a->loc), 1};
      if (pl.shape >= 0) {
        // cells = count * stride of the first dimension (as the caller passed them)
        const Ref n = temp(1);
        emit(Op::MUL_I, n, static_cast<Ref>(pl.shape), static_cast<Ref>(pl.shape) + 1, 0, a->loc);
        return {addr, 0, n};
      }
      return {addr, static_cast<std::int32_t>(cell_count(at))};
    }
    const Operand v = value(a);
    return {Operand{address_of(Place{false, v.ref, at}, a->loc), 1},
            static_cast<std::int32_t>(v.cells)};
  }
  /// The two cells of each builtin/host argument from `base` on: value and -1, or address and
  /// cell count.
  void emit_call_args(Ref base, const std::vector<CallArg>& parts, SourceLoc loc) {
    std::uint32_t off = 0;
    for (const CallArg& p : parts) {
      emit(Op::MOV, base + static_cast<Ref>(off), p.v.ref, 0, 0, loc);
      if (p.n_cell >= 0) {
        emit(Op::MOV, base + static_cast<Ref>(off + 1), p.n_cell, 0, 0, loc);
      } else {
        emit(Op::CONST, base + static_cast<Ref>(off + 1), p.n, 0, 0, loc);
      }
      off += 2;
    }
  }

  /// A function of the host or a plugin (vm/host_functions.h): arguments as for builtins, two
  /// cells each (a value and -1, or the address of a string and its cell count).
  Operand call_host(const RoutineInfo& r, std::span<ast::Expr* const> args, SourceLoc loc,
                    const Type* result_type) {
    Image::HostCall hc;
    hc.name = std::string(r.name);
    hc.function = r.function;
    if (r.function && (!host_kind(r.return_type, hc.ret) || hc.ret == HostValue::Kind::String ||
                       hc.ret == HostValue::Kind::Char)) {
      fail(loc, "host function " + hc.name + ": return type not INT, REAL or BOOL");
    }
    std::vector<CallArg> parts;
    for (std::size_t i = 0; i < r.params.size(); ++i) {
      const Param& prm = r.params[i];
      HostValue::Kind k{};
      if (prm.mode != ParamMode::In || !host_kind(prm.type, k)) {
        fail(loc, "host function " + hc.name + ": parameter " + std::to_string(i + 1) +
                      " must be IN of INT, REAL, BOOL, CHAR or CHAR[]");
      }
      if (i >= args.size() || args[i] == nullptr)
        fail(loc, "omitted argument " + std::to_string(i + 1));
      hc.params.push_back(k);
      const ast::Expr* a = args[i];
      if (k == HostValue::Kind::String) {
        parts.push_back(arg_by_address(a));
      } else {
        parts.push_back(CallArg{value_as(a, prm.type)});
      }
    }
    const Ref base = temp(static_cast<std::uint32_t>(std::max<std::size_t>(1, parts.size()) * 2));
    emit_call_args(base, parts, loc);
    const std::uint32_t rc = result_type ? cell_count(result_type) : 0;
    const Ref result = temp(std::max<std::uint32_t>(1, rc));
    // The host acts on the cell (a camera image at the robot's pose, I/O): the robot stands
    // still at the programmed point first, unless CONTINUE.
    advance_stop(loc, false);
    std::int32_t index = -1;
    for (std::size_t i = 0; i < img_.host_calls.size(); ++i) {
      if (img_.host_calls[i].name == hc.name) index = static_cast<std::int32_t>(i);
    }
    if (index < 0) {
      img_.host_calls.push_back(std::move(hc));
      index = static_cast<std::int32_t>(img_.host_calls.size() - 1);
    }
    emit(Op::CALL_HOST, index, base, result, static_cast<std::int32_t>(parts.size()), loc);
    return Operand{result, rc};
  }

  Operand call_builtin(const RoutineInfo& r, std::span<ast::Expr* const> args, SourceLoc loc,
                       const Type* result_type) {
    const BuiltinId id = builtin_id(r.name, args.empty() ? nullptr : type_of(args[0]));
    if (id == BuiltinId::None) fail(loc, "builtin function " + std::string(r.name));
    // Arguments: a value (one cell) for INT/REAL/ENUM parameters; for CHAR arrays and OUT
    // parameters an address and the number of cells.
    std::vector<CallArg> parts;
    for (std::size_t i = 0; i < args.size(); ++i) {
      const ast::Expr* a = args[i];
      if (a == nullptr) fail(loc, "omitted argument");
      const Type* at = type_of(a);
      const bool ref = builtin_arg_by_ref(id, i) || at->is_array() ||
                       at->kind == TypeKind::String || at->kind == TypeKind::Struc;
      if (ref) {
        parts.push_back(arg_by_address(a));
      } else {
        const Type* want = builtin_arg_type(id, i, p_.types);
        parts.push_back(CallArg{want ? value_as(a, want) : value(a)});
      }
    }
    const Ref base = temp(static_cast<std::uint32_t>(parts.size() * 2));
    emit_call_args(base, parts, loc);
    if ((id == BuiltinId::SetKrlMsg || id == BuiltinId::SetKrlDlg) && parts.size() == 4 &&
        routine_ != nullptr && !adv_stop_done_ && !continue_active_) {
      // KrlMsgOpt_T.VL_STOP (its first component; TRUE or unset): the message is shown when the
      // main run gets there, not when the advance run passes.
      emit(Op::ADV_STOP_IF, parts[3].v.ref, 0, 0, 0, loc);
    }
    const std::uint32_t rc = result_type ? cell_count(result_type) : 0;
    const Ref result = temp(std::max<std::uint32_t>(1, rc));
    emit(Op::CALL_BUILTIN, static_cast<std::int32_t>(id), base, result,
         static_cast<std::int32_t>(parts.size()), loc);
    return Operand{result, rc};
  }

  const Program& p_;
  DiagnosticSink& diags_;
  Image& img_;
  std::unordered_map<std::uint32_t, std::uint32_t> sym_static_;  // symbol id -> statics index
  std::unordered_map<std::int32_t, Ref> const_static_;           // literal bits -> static cell
  std::map<std::string, std::uint32_t> sys_static_;
  // per routine
  Code* code_ = nullptr;
  const RoutineInfo* routine_ = nullptr;
  std::unordered_map<std::uint32_t, Local> local_;
  std::map<std::string, std::uint32_t> labels_;
  std::vector<std::pair<std::uint32_t, std::string>> pending_gotos_;
  std::vector<std::vector<std::uint32_t>> loops_;  // EXIT jumps per open loop
  std::uint32_t temp_base_ = 0, next_temp_ = 0, max_cells_ = 0;
  std::uint32_t barrier_ = 0;  // instructions before this index are not fused with later ones
  bool stmt_start_ = false;
  // advance-run stops: one per statement, none in the statement after CONTINUE
  bool continue_next_ = false;
  bool continue_active_ = false;
  bool adv_stop_done_ = false;
  std::vector<DeferredInterrupt> deferred_interrupts_;
  std::vector<std::tuple<const ast::Expr*, std::size_t, std::string>> deferred_cyc_;
  std::vector<std::tuple<const ast::TriggerStmt*, std::size_t, std::string>> deferred_triggers_;
  std::vector<std::tuple<const ast::AnalogStmt*, std::size_t, std::string>> deferred_analog_;
};

}  // namespace

namespace {

void frame_form(Instr& in);
void fuse_loop_steps(Code& code);

/// fold_literals: the immediate form `k` of an operation on a literal c; `commutes`: a literal b
/// may be exchanged with c; `mirrored`: the form for a literal b with the comparison turned.
struct ImmediateForm {
  Op op, k;
  bool commutes;
  Op mirrored;
};
constexpr ImmediateForm kImmediateForms[] = {
    {Op::ADD_I, Op::ADD_IK, true, Op::kCount},
    {Op::SUB_I, Op::SUB_IK, false, Op::kCount},
    {Op::MUL_I, Op::MUL_IK, true, Op::kCount},
    {Op::DIV_I, Op::DIV_IK, false, Op::kCount},
    {Op::ADD_R, Op::ADD_RK, true, Op::kCount},
    {Op::SUB_R, Op::SUB_RK, false, Op::kCount},
    {Op::MUL_R, Op::MUL_RK, true, Op::kCount},
    {Op::DIV_R, Op::DIV_RK, false, Op::kCount},
    {Op::JF_EQ_I, Op::JF_EQ_IK, false, Op::JF_EQ_IK},
    {Op::JF_NE_I, Op::JF_NE_IK, false, Op::JF_NE_IK},
    {Op::JF_LT_I, Op::JF_LT_IK, false, Op::JF_GT_IK},
    {Op::JF_LE_I, Op::JF_LE_IK, false, Op::JF_GE_IK},
    {Op::JF_GT_I, Op::JF_GT_IK, false, Op::JF_LT_IK},
    {Op::JF_GE_I, Op::JF_GE_IK, false, Op::JF_LE_IK},
};
const ImmediateForm* immediate_form(Op op) {
  for (const ImmediateForm& f : kImmediateForms) {
    if (f.op == op) return &f;
  }
  return nullptr;
}

/// frame_form: the `_F` form of an operation and the operands that must be frame cells for it.
enum : std::uint8_t { kFrameA = 1, kFrameB = 2, kFrameC = 4, kFrameD = 8 };
struct FrameForm {
  Op op, f;
  std::uint8_t frame;
};
constexpr std::uint8_t kFrameABC = kFrameA | kFrameB | kFrameC;
constexpr FrameForm kFrameForms[] = {
    {Op::ADD_I, Op::ADD_IF, kFrameABC},
    {Op::SUB_I, Op::SUB_IF, kFrameABC},
    {Op::MUL_I, Op::MUL_IF, kFrameABC},
    {Op::ADD_IK, Op::ADD_IKF, kFrameA | kFrameB},
    {Op::SUB_IK, Op::SUB_IKF, kFrameA | kFrameB},
    {Op::MUL_IK, Op::MUL_IKF, kFrameA | kFrameB},
    {Op::ADD_R, Op::ADD_RF, kFrameABC},
    {Op::SUB_R, Op::SUB_RF, kFrameABC},
    {Op::MUL_R, Op::MUL_RF, kFrameABC},
    {Op::ADD_RK, Op::ADD_RKF, kFrameA | kFrameB},
    {Op::SUB_RK, Op::SUB_RKF, kFrameA | kFrameB},
    {Op::MUL_RK, Op::MUL_RKF, kFrameA | kFrameB},
    {Op::JF_EQ_IK, Op::JF_EQ_IKF, kFrameB},
    {Op::JF_NE_IK, Op::JF_NE_IKF, kFrameB},
    {Op::JF_LT_IK, Op::JF_LT_IKF, kFrameB},
    {Op::JF_LE_IK, Op::JF_LE_IKF, kFrameB},
    {Op::JF_GT_IK, Op::JF_GT_IKF, kFrameB},
    {Op::JF_GE_IK, Op::JF_GE_IKF, kFrameB},
    // end and step (c, d) are always the loop's frame temporaries
    {Op::FOR_NEXT, Op::FOR_NEXT_F, kFrameB | kFrameC | kFrameD},
    {Op::STORE_CELL, Op::STORE_CELL_F, kFrameABC},
    {Op::LOAD_CELL, Op::LOAD_CELL_F, kFrameABC},
};

/// The last pass: operations whose operand c is a literal cell take the literal as an immediate
/// (`add.i r5,r5,s15398` with s15398 = 1 becomes `add.ik r5,r5,1`); `mov` of a literal becomes
/// `const`. Literal cells are set at load and never written, so the value is the same; the
/// interpreter saves the cell's load and validity check.
void fold_literals(Image& img) {
  std::unordered_map<Ref, std::int32_t> lit;
  for (std::size_t i = 0; i + 1 < img.const_cells.size(); i += 2) {
    lit.emplace(static_ref(img.const_cells[i]), static_cast<std::int32_t>(img.const_cells[i + 1]));
  }
  auto literal = [&](Ref r, std::int32_t& bits) {
    const auto it = r < 0 ? lit.find(r) : lit.end();
    if (it == lit.end()) return false;
    bits = it->second;
    return true;
  };
  for (Code& code : img.codes) {
    for (Instr& in : code.instrs) {
      std::int32_t bits = 0;
      switch (in.op) {
        case Op::MOV:
          if (literal(in.b, bits)) {
            in.op = Op::CONST;
            in.b = bits;
          }
          continue;
        case Op::STORE_CELL:
          if (in.b >= 0 && in.c >= 0 && literal(in.a, bits)) {
            in.op = Op::STORE_CELL_KF;  // `A[I] = TRUE` on a local array
            in.a = bits;
          }
          continue;
        default:
          break;
      }
      const ImmediateForm* form = immediate_form(in.op);
      if (form == nullptr) continue;
      std::int32_t other = 0;
      if (literal(in.c, bits)) {
        if (literal(in.b, other)) continue;  // both literals: left as it is (rare)
        in.op = form->k;
        in.c = bits;
      } else if ((form->commutes || form->mirrored != Op::kCount) && literal(in.b, bits)) {
        in.op = form->commutes ? form->k : form->mirrored;
        in.b = in.c;
        in.c = bits;
      }
    }
    for (Instr& in : code.instrs) frame_form(in);
    fuse_loop_steps(code);
  }
}

/// `J = J + I` (or `+ 1`) right before the test of a WHILE/REPEAT loop on J: one dispatch for
/// both. The test stays where it is (the loop's first entry jumps to it) and gives the fused
/// instruction its target and immediate; the interpreter runs the two apart while stepping.
void fuse_loop_steps(Code& code) {
  // The three groups list the comparisons in the same order (opcodes.def).
  constexpr auto at = [](Op o) { return static_cast<int>(o); };
  static_assert(at(Op::JF_GE_IKF) - at(Op::JF_EQ_IKF) == 5);
  static_assert(at(Op::ADD_JF_GE_IKF) - at(Op::ADD_JF_EQ_IKF) == 5);
  static_assert(at(Op::ADDK_JF_GE_IKF) - at(Op::ADDK_JF_EQ_IKF) == 5);
  std::vector<Instr>& ins = code.instrs;
  for (std::size_t i = 0; i + 1 < ins.size(); ++i) {
    Instr& add = ins[i];
    const Instr& test = ins[i + 1];
    if ((add.op != Op::ADD_IF && add.op != Op::ADD_IKF) || test.b != add.a) continue;
    const int cmp = at(test.op) - at(Op::JF_EQ_IKF);
    if (cmp < 0 || cmp > 5) continue;
    const Op first = add.op == Op::ADD_IKF ? Op::ADDK_JF_EQ_IKF : Op::ADD_JF_EQ_IKF;
    add.op = static_cast<Op>(at(first) + cmp);
  }
}

/// The _F form of an operation whose cell operands are all frame cells (no static-cell test).
void frame_form(Instr& in) {
  if (in.op == Op::RET_VAL) {
    if (in.a >= 0 && in.b == 1 && in.c == 1) in.op = Op::RET_VAL1_F;
    return;
  }
  const std::uint8_t frame = (in.a >= 0 ? kFrameA : 0) | (in.b >= 0 ? kFrameB : 0) |
                             (in.c >= 0 ? kFrameC : 0) | (in.d >= 0 ? kFrameD : 0);
  for (const FrameForm& f : kFrameForms) {
    if (f.op != in.op) continue;
    if ((frame & f.frame) == f.frame) in.op = f.f;
    return;
  }
}

}  // namespace

std::unique_ptr<Image> compile(const Program& program, DiagnosticSink& diags) {
  auto img = std::make_unique<Image>();
  Compiler(program, diags, *img).run();
  fold_literals(*img);
  return img;
}

}  // namespace krcell::vm
