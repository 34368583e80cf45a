// The semantic checker of the KRL front end (internal interface shared by the linker and the
// checker stages). Users call link_and_check() in linker.h.
//
// Stages, one file each:
//   linker.cpp          modules (SRC + DAT), global names, EXT prototypes against routines
//   checker_decls.cpp   declarations: types, variables, signals, imports, data lists, routines
//   checker_expr.cpp    expressions: names, types per manual chapter 2.3, aggregates, calls
//   checker_stmt.cpp    statements: control flow, motion, interrupts, triggers, I/O
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "krl/ast.h"
#include "krl/diagnostics.h"
#include "krl/program.h"
#include "krl/source.h"

namespace krcell::krl::detail {

/// Where checking happens: a routine (with its module) or a data list (routine == nullptr).
struct Ctx {
  ModuleInfo* module = nullptr;
  RoutineInfo* routine = nullptr;
  bool submit = false;               ///< inside a .SUB file
  bool system = false;               ///< inside a shipped system module
  int loops = 0;                     ///< enclosing FOR/WHILE/REPEAT/LOOP
  bool in_spline = false;            ///< inside SPLINE/PTP_SPLINE ... ENDSPLINE
  NameMap<std::uint8_t> undeclared;  ///< names already reported as 2135 in this routine
};

class Checker {
 public:
  Checker(Program& p, const SourceManager& sm, DiagnosticSink& d,
          std::span<const std::string> host_prototypes = {});
  void run(std::span<const ast::Module* const> modules);

  // ---- linker (linker.cpp) -----------------------------------------------------------------
 private:
  void group_modules(std::span<const ast::Module* const> modules);
  void declare_global_routines();
  void link_prototypes();
  void check_file_names();

  // ---- declarations (checker_decls.cpp) ----------------------------------------------------
  void declare_types(ModuleInfo& m);
  void fill_strucs();
  void fill_struc(Ctx& c, const ast::StrucDecl* d, Type* t);
  void check_recursion(const ast::StrucDecl* d, Type* t);
  void resolve_imports();
  void declare_data(ModuleInfo& m);
  void declare_routine(ModuleInfo& m, RoutineInfo& r);
  void check_data_initializers(ModuleInfo& m);
  void declare_decl(Ctx& c, const ast::Decl* d, bool in_routine, bool late);
  void declare_var(Ctx& c, const ast::VarDecl* v, bool in_routine);
  void declare_signal(Ctx& c, const ast::SignalDecl* s, bool in_routine);
  void declare_ext(Ctx& c, const ast::ExtDecl* e, bool in_routine);
  void declare_import(Ctx& c, const ast::ImportDecl* d);
  void declare_type_decl(Ctx& c, const ast::Decl* d, TypeScope& into, bool global_scope);
  const Type* resolve_type(Ctx& c, const ast::TypeRef& t);
  const Type* resolve_type_name(Ctx& c, Name n);
  const Type* resolve_spelling(const TypeSpelling& t, SourceLoc loc, std::string_view what);
  /// Applies array dimensions to a type (8462 for a bad dimension; open ones only if allowed).
  const Type* with_dims(Ctx& c, const Type* base, std::span<ast::Expr* const> dims, bool open_ok,
                        SourceLoc loc);
  Symbol* new_symbol(SymKind k, Name n, const Type* t, SourceLoc loc);
  /// Enters `s` into `scope`; reports 2324 (dual declaration) with a note if taken.
  bool enter(Scope& scope, Symbol* s);
  bool enter_global(Symbol* s);
  RoutineInfo* new_builtin(std::uint32_t index, SourceLoc loc);
  const Type* type_of_proto_param(Ctx& c, const ast::ProtoParam& p);

  // ---- expressions (checker_expr.cpp) ------------------------------------------------------
 public:
  /// Checks an expression and annotates it; `hint` types untyped aggregates and #ENUM values;
  /// `undeclared` is the error to report for an undeclared bare name here (2135, or the
  /// context's error where the context expects a type, as the controller does).
  const Type* expr(Ctx& c, ast::Expr* e, const Type* hint = nullptr,
                   Err undeclared = Err::NotDeclared);

 private:
  const Type* name_ref(Ctx& c, ast::NameRef* n, Err undeclared, bool implicit_ok = true);
  /// Enters an undeclared name of a routine as an implicit POS variable.
  Symbol* implicit_pos(Ctx& c, Name n, SourceLoc loc);
  const Type* index_expr(Ctx& c, ast::IndexExpr* e);
  const Type* member_expr(Ctx& c, ast::MemberExpr* e);
  const Type* call_expr(Ctx& c, ast::CallExpr* e);
  const Type* binary_expr(Ctx& c, ast::BinaryExpr* e);
  const Type* aggregate(Ctx& c, ast::AggregateExpr* e, const Type* hint);
  const Type* enum_lit(Ctx& c, ast::EnumLit* e, const Type* hint);
  /// Expression that must have type INT (indices, FOR bounds): 2249 otherwise.
  void expect_int(Ctx& c, ast::Expr* e);
  void expect_bool(Ctx& c, ast::Expr* e);
  void expect_numeric(Ctx& c, ast::Expr* e);
  /// Value for a variable of type dst: reports 8401/8405/8450 (or `incompatible`) on mismatch.
  void expect_assignable(Ctx& c, const Type* dst, ast::Expr* value, SourceLoc loc,
                         Err incompatible = Err::TypeMismatch);
  /// Target of an assignment/OUT argument: type, and 8415/8417/8448/8432 when not writable.
  const Type* target(Ctx& c, ast::Expr* e, bool report_write = true, bool implicit_ok = true);
  Symbol* lookup(Ctx& c, Name n);
  Symbol* lookup_system(Name n, SourceLoc loc);
  const RoutineInfo* lookup_routine(Ctx& c, const ast::Name& n, bool report);
  void check_args(Ctx& c, const RoutineInfo& r, std::span<ast::Expr* const> args, SourceLoc loc);
  /// The variable an lvalue-shaped expression is rooted in (NameRef under Index/Member).
  const Symbol* root_symbol(const ast::Expr* e) const;
  static bool is_whole_array_ref(const ast::Expr* e);

 public:
  std::optional<std::int64_t> const_int(Ctx& c, const ast::Expr* e);

  // ---- statements (checker_stmt.cpp) -------------------------------------------------------
 private:
  void check_routine(ModuleInfo& m, RoutineInfo& r);
  void check_body(Ctx& c, std::span<ast::Stmt* const> body);
  void stmt(Ctx& c, ast::Stmt* s);
  void assign_stmt(Ctx& c, ast::AssignStmt* s);
  void call_stmt(Ctx& c, ast::CallStmt* s, bool as_interrupt);
  void for_stmt(Ctx& c, ast::ForStmt* s);
  void switch_stmt(Ctx& c, ast::SwitchStmt* s);
  void interrupt_decl(Ctx& c, ast::InterruptDeclStmt* s);
  void interrupt_condition(Ctx& c, ast::Expr* e, bool top);
  void cycflag_expr(Ctx& c, const ast::Expr* e);
  void trigger_stmt(Ctx& c, ast::TriggerStmt* s);
  void analog_stmt(Ctx& c, ast::AnalogStmt* s);
  void motion_stmt(Ctx& c, ast::MotionStmt* s);
  void motion_point(Ctx& c, ast::MotionStmt* s, ast::Expr* p, bool cartesian_only);
  void spline_stmt(Ctx& c, ast::SplineStmt* s);
  void with_clause(Ctx& c, std::span<const ast::WithAssign> with);
  void check_priority(Ctx& c, ast::Expr* e, bool allow_auto);
  void check_labels(Ctx& c, std::span<ast::Stmt* const> body);
  void check_interrupt_only();

 public:
  Program& p;
  const SourceManager& sm;
  DiagnosticSink& diags;

  Diagnostic* report(Err e, SourceLoc loc, std::string detail = {});
  void note(Diagnostic* d, SourceLoc loc, std::string text);

 private:
  NameMap<std::uint32_t> sysvar_index_;   // name -> system_variables() index
  NameMap<std::uint32_t> builtin_index_;  // name -> builtins_ index
  std::vector<BuiltinEntry> builtins_;    // builtin_functions(), then the host functions
  NameMap<const Type*> enum_owner_;       // #VALUE -> first ENUM type declaring it
  struct Pending {
    const ast::StrucDecl* decl;
    Type* type;
    Ctx* ctx;
  };
  std::vector<Pending> strucs_;
  std::vector<std::unique_ptr<Ctx>> type_ctxs_;
  struct InterruptOnly {
    const RoutineInfo* routine;
    SourceLoc loc;
    bool brake;
  };
  std::vector<InterruptOnly> interrupt_only_;  // BRAKE/RESUME and $OUT_C writes
  std::vector<InterruptOnly> out_c_writes_;
  std::vector<RoutineInfo*> prototypes_;
  struct PendingImport {
    Symbol* sym;
    const ast::ImportDecl* decl;
  };
  std::vector<PendingImport> imports_;
  Name n_cycflag_, n_out_c_, n_in_, n_out_, n_anin_, n_anout_, n_pulse_, n_channel_;
};

}  // namespace krcell::krl::detail
