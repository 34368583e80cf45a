#include "vm/builtins.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "krl/program.h"
#include "krl/types.h"
#include "motion/frame.h"
#include "vm/interpreter.h"
#include "vm/values.h"

namespace krcell::vm {

namespace {

struct Named {
  std::string_view name;
  BuiltinId id;
};
constexpr Named kNames[] = {
    {"ABS", BuiltinId::AbsR},
    {"SQRT", BuiltinId::Sqrt},
    {"SIN", BuiltinId::Sin},
    {"COS", BuiltinId::Cos},
    {"TAN", BuiltinId::Tan},
    {"ACOS", BuiltinId::Acos},
    {"ATAN2", BuiltinId::Atan2},
    {"STRDECLLEN", BuiltinId::StrDeclLen},
    {"STRLEN", BuiltinId::StrLen},
    {"STRCLEAR", BuiltinId::StrClear},
    {"STRADD", BuiltinId::StrAdd},
    {"STRFIND", BuiltinId::StrFind},
    {"STRCOMP", BuiltinId::StrComp},
    {"STRCOPY", BuiltinId::StrCopy},
    {"GET_SIG_INF", BuiltinId::GetSigInf},
    {"SET_KRLMSG", BuiltinId::SetKrlMsg},
    {"EXISTS_KRLMSG", BuiltinId::ExistsKrlMsg},
    {"CLEAR_KRLMSG", BuiltinId::ClearKrlMsg},
    {"SET_KRLDLG", BuiltinId::SetKrlDlg},
    {"EXISTS_KRLDLG", BuiltinId::ExistsKrlDlg},
    {"VARSTATE", BuiltinId::VarState},
};

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::size_t kMaxStringAdd = 470;  // StrAdd: 0 beyond 470 characters (manual 2.5.4)

float real_of(std::uint32_t c) {
  return std::bit_cast<float>(c);
}
std::uint32_t cell_of(float f) {
  return std::bit_cast<std::uint32_t>(f);
}

/// One argument as the compiler passes it: a value, or an address with a cell count.
struct Arg {
  std::uint32_t value;
  bool value_valid;
  std::int32_t count;  ///< -1: by value
};

Arg arg(const std::uint32_t* args, const std::uint8_t* valid, int k) {
  return Arg{args[2 * k], valid[2 * k] != 0, static_cast<std::int32_t>(args[2 * k + 1])};
}

/// The characters currently assigned to a string argument (the valid prefix).
std::string string_arg(Interpreter& vm, const Arg& a) {
  if (a.count < 0) return a.value_valid ? std::string(1, static_cast<char>(a.value)) : "";
  return string_at(vm, static_cast<std::int32_t>(a.value), a.count);
}

/// Writes `s` into a CHAR array argument; the cells after it become invalid.
bool set_string(Interpreter& vm, const Arg& a, const std::string& s) {
  if (a.count < 0 || s.size() > static_cast<std::size_t>(a.count)) return false;
  const auto addr = static_cast<std::int32_t>(a.value);
  for (std::int32_t k = 0; k < a.count; ++k) {
    const std::int32_t p = addr >= 0 ? addr + k : addr - k;
    std::uint32_t* c = vm.cell_at(p);
    if (!c) return false;
    vm.note_write(p);  // a data-list CHAR array is persisted
    if (static_cast<std::size_t>(k) < s.size()) {
      *c = static_cast<unsigned char>(s[static_cast<std::size_t>(k)]);
      *vm.valid_at(p) = 1;
    } else {
      *vm.valid_at(p) = 0;
    }
  }
  return true;
}

/// The valid prefix of `count` CHAR cells at address `addr` (+ `off` cells).
std::string chars_at(Interpreter& vm, std::int32_t addr, std::int32_t off, std::int32_t count) {
  std::string s;
  for (std::int32_t k = 0; k < count; ++k) {
    const std::int32_t p = addr >= 0 ? addr + off + k : addr - off - k;
    const std::uint8_t* v = vm.valid_at(p);
    if (!v || !*v) break;
    s += static_cast<char>(*vm.cell_at(p));
  }
  return s;
}

}  // namespace

std::string string_at(Interpreter& vm, std::int32_t addr, std::int32_t count) {
  // An open array parameter (`sText[]` passed on) has no length here (count 0): its value ends
  // at the first invalid cell, at most 1024 characters.
  return chars_at(vm, addr, 0, count == 0 ? 1024 : count);
}

namespace {

/// A cell at address `addr` + `off` if it is valid.
const std::uint32_t* valid_cell(Interpreter& vm, std::int32_t addr, std::int32_t off) {
  const std::int32_t p = addr >= 0 ? addr + off : addr - off;
  const std::uint8_t* v = vm.valid_at(p);
  return v && *v ? vm.cell_at(p) : nullptr;
}

/// The text of a KSS 8 message (Set_KrlMsg, Set_KrlDlg): MSG_TXT with %1..%3 replaced by the
/// parameters. Layouts as declared in $OPERATE.DAT: KRLMSG_T {MODUL[24], NR, MSG_TXT[80]},
/// KRLMSGPAR_T {PAR_TYPE, PAR_TXT[26], PAR_INT, PAR_REAL, PAR_BOOL} (30 cells).
struct KrlMsgText {
  std::string module;
  std::int32_t number = 0;
  std::string text;
};

KrlMsgText krlmsg_text(Interpreter& vm, std::int32_t msg, std::int32_t pars,
                       std::int32_t par_cells) {
  KrlMsgText out;
  out.module = chars_at(vm, msg, 0, 24);
  const std::uint32_t* nr = valid_cell(vm, msg, 24);
  out.number = nr ? static_cast<std::int32_t>(*nr) : 0;
  std::string& text = out.text;
  text = chars_at(vm, msg, 25, 80);
  constexpr std::int32_t kPar = 30;
  for (std::int32_t i = 0; i < 3 && (i + 1) * kPar <= par_cells; ++i) {
    const std::int32_t base = i * kPar;
    std::string value;
    const std::uint32_t* type = valid_cell(vm, pars, base);
    if (type == nullptr || *type == 3) {  // #EMPTY or unset
      value.clear();
    } else if (std::string t = chars_at(vm, pars, base + 1, 26); !t.empty()) {
      value = t;
    } else if (const std::uint32_t* pi = valid_cell(vm, pars, base + 27)) {
      value = std::to_string(static_cast<std::int32_t>(*pi));
    } else if (const std::uint32_t* pr = valid_cell(vm, pars, base + 28)) {
      value = format_real(std::bit_cast<float>(*pr));
    } else if (const std::uint32_t* pb = valid_cell(vm, pars, base + 29)) {
      value = *pb ? "TRUE" : "FALSE";
    }
    const std::string tag = "%" + std::to_string(i + 1);
    for (std::size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at)) {
      text.replace(at, tag.size(), value);
      at += value.size();
    }
  }
  return out;
}

/// KRLMSGOPT_T {VL_STOP, CLEAR_P_RESET, CLEAR_P_SAW, LOG_TO_DB}: Clear_P_Reset, TRUE unless
/// the program set it FALSE.
bool clear_on_reset(Interpreter& vm, const Arg& opt) {
  if (opt.count < 2) return true;
  const std::uint32_t* c = valid_cell(vm, static_cast<std::int32_t>(opt.value), 1);
  return c == nullptr || *c != 0;
}

/// SET_KRLMSG(type, msg, par[], opt): the message into the window; its handle, -1 on error.
std::int32_t set_krlmsg(Interpreter& vm, std::uint32_t kind_ordinal, std::int32_t msg,
                        std::int32_t pars, std::int32_t par_cells, const Arg& opt) {
  system::MessageWindow* w = vm.message_window();
  if (w == nullptr) return -1;
  // EKRLMSGTYPE NOTIFY, STATE, QUIT, WAITING, DIALOG. A dialog needs its soft keys: it is
  // shown by SET_KRLDLG, so SET_KRLMSG(#DIALOG, ...) is refused (-1) like a wrong type.
  if (kind_ordinal == 5) return -1;
  KrlMsgText m = krlmsg_text(vm, msg, pars, par_cells);
  system::MessageKind kind = system::MessageKind::Notify;
  if (kind_ordinal == 2 || kind_ordinal == 4) kind = system::MessageKind::State;
  if (kind_ordinal == 3) kind = system::MessageKind::Ack;
  const std::int32_t h = w->add(kind, m.number, std::move(m.module), vm.now(), std::move(m.text));
  // Notifications stay until the operator removes them (not by a program reset).
  if (kind != system::MessageKind::Notify && clear_on_reset(vm, opt)) w->set_clear_on_reset(h);
  return h;
}

/// SET_KRLDLG(msg, par[], softkeys[], opt): a dialog with up to 7 soft keys,
/// KRLMSGDLGSK_T {SK_TYPE, SK_TXT[10]} (11 cells); a key of type #EMPTY (or unset) is not shown.
/// Returns the handle, -1 if the dialog cannot be shown (see MessageWindow::add_dialog).
std::int32_t set_krldlg(Interpreter& vm, std::int32_t msg, std::int32_t pars,
                        std::int32_t par_cells, std::int32_t keys, std::int32_t key_cells) {
  system::MessageWindow* w = vm.message_window();
  if (w == nullptr) return -1;
  KrlMsgText m = krlmsg_text(vm, msg, pars, par_cells);
  constexpr std::int32_t kKey = 11;
  std::vector<std::string> softkeys;
  for (std::int32_t i = 0; i < 7 && (i + 1) * kKey <= key_cells; ++i) {
    const std::uint32_t* type = valid_cell(vm, keys, i * kKey);
    // KRLMSGPARTYPE_T VALUE, KEY, EMPTY: #KEY names a text of the message database, which
    // krcell does not have, so the key itself is shown.
    softkeys.push_back(type == nullptr || *type == 3 ? std::string()
                                                     : chars_at(vm, keys, i * kKey + 1, 10));
  }
  // A dialog is always removed by a program reset (KSS: Clear_P_Reset is TRUE for dialogs).
  const std::int32_t h = w->add_dialog(m.number, std::move(m.module), vm.now(), std::move(m.text),
                                       std::move(softkeys));
  if (h > 0) w->set_clear_on_reset(h);
  return h;
}

/// Writes an INT into a by-reference argument (one cell).
bool set_int_arg(Interpreter& vm, const Arg& a, std::int32_t v) {
  if (a.count < 1) return false;
  const auto p = static_cast<std::int32_t>(a.value);
  std::uint32_t* c = vm.cell_at(p);
  if (c == nullptr) return false;
  vm.note_write(p);  // a data-list variable is persisted
  *c = static_cast<std::uint32_t>(v);
  *vm.valid_at(p) = 1;
  return true;
}

char upper(char c) {
  return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c;
}

/// ENUM #CASE_SENS / #NOT_CASE_SENS: ordinal 1 is the first value (#CASE_SENS).
bool case_sensitive(Interpreter& vm, std::uint32_t ordinal) {
  (void)vm;
  return ordinal == 1;
}

/// Offsets of the Cartesian components of a FRAME/POS/E6POS value.
struct GeoLayout {
  int x = -1, y = -1, z = -1, a = -1, b = -1, c = -1;
  bool ok() const { return x >= 0 && y >= 0 && z >= 0 && a >= 0 && b >= 0 && c >= 0; }
};

GeoLayout geo_layout(const krl::Type* t) {
  GeoLayout g;
  int off = 0;
  for (const auto& comp : t->components) {
    const std::string_view n = comp.name;
    if (n == "X") g.x = off;
    if (n == "Y") g.y = off;
    if (n == "Z") g.z = off;
    if (n == "A") g.a = off;
    if (n == "B") g.b = off;
    if (n == "C") g.c = off;
    off += static_cast<int>(cell_count(comp.type));
  }
  return g;
}

bool geo_op(Interpreter& vm, const std::uint32_t* args, std::uint32_t* result, std::uint8_t* rv) {
  const krl::Program* p = vm.image().program;
  const krl::Type* lt = p->type(args[1]);
  const krl::Type* rt = p->type(args[3]);
  if (!lt || !rt) {
    vm.fail(krl::Err::CodegenInternal, "geometric operator types");
    return false;
  }
  const GeoLayout lg = geo_layout(lt), rg = geo_layout(rt);
  if (!lg.ok() || !rg.ok()) {
    vm.fail(krl::Err::CodegenInternal, "geometric operator operands");
    return false;
  }
  const auto la = static_cast<std::int32_t>(args[0]);
  const auto ra = static_cast<std::int32_t>(args[2]);
  auto read = [&](std::int32_t base, int off, double& out) {
    const std::int32_t p2 = base >= 0 ? base + off : base - off;
    const std::uint8_t* v = vm.valid_at(p2);
    if (!v || !*v) return false;
    out = real_of(*vm.cell_at(p2));
    return true;
  };
  motion::Frame l, r;
  const bool ok = read(la, lg.x, l.x) && read(la, lg.y, l.y) && read(la, lg.z, l.z) &&
                  read(la, lg.a, l.a) && read(la, lg.b, l.b) && read(la, lg.c, l.c) &&
                  read(ra, rg.x, r.x) && read(ra, rg.y, r.y) && read(ra, rg.z, r.z) &&
                  read(ra, rg.a, r.a) && read(ra, rg.b, r.b) && read(ra, rg.c, r.c);
  if (!ok) {
    vm.fail(krl::Err::ValueInvalid, "component of an operand of the geometric operator");
    return false;
  }
  const motion::Frame res = motion::compose(l, r);
  // The result has the right operand's type: its other components (S, T, E1..) are copied.
  const std::uint32_t n = cell_count(rt);
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::int32_t p2 =
        ra >= 0 ? ra + static_cast<std::int32_t>(k) : ra - static_cast<std::int32_t>(k);
    result[k] = *vm.cell_at(p2);
    rv[k] = *vm.valid_at(p2);
  }
  const auto put = [&](int off, double v) {
    result[off] = cell_of(static_cast<float>(v));
    rv[off] = 1;
  };
  put(rg.x, res.x);
  put(rg.y, res.y);
  put(rg.z, res.z);
  put(rg.a, res.a);
  put(rg.b, res.b);
  put(rg.c, res.c);
  return true;
}

}  // namespace

BuiltinId builtin_id(std::string_view upper_name, const krl::Type* first_arg) {
  for (const Named& n : kNames) {
    if (n.name != upper_name) continue;
    if (n.id == BuiltinId::AbsR && first_arg && first_arg->kind == krl::TypeKind::Int) {
      return BuiltinId::AbsI;
    }
    return n.id;
  }
  return BuiltinId::None;
}

std::string_view builtin_name(BuiltinId id) {
  if (id == BuiltinId::AbsI) return "ABS";
  if (id == BuiltinId::GeoOp) return ":";
  for (const Named& n : kNames) {
    if (n.id == id) return n.name;
  }
  return "?";
}

bool builtin_arg_by_ref(BuiltinId id, std::size_t index) {
  // EXISTS_KRLDLG(handle, answer:OUT) writes the soft key number.
  return id == BuiltinId::ExistsKrlDlg && index == 1;
}

const krl::Type* builtin_arg_type(BuiltinId id, std::size_t index, const krl::TypeTable& types) {
  switch (id) {
    case BuiltinId::Sqrt:
    case BuiltinId::Sin:
    case BuiltinId::Cos:
    case BuiltinId::Tan:
    case BuiltinId::Acos:
    case BuiltinId::Atan2:
    case BuiltinId::AbsR:
      return types.real_type();
    case BuiltinId::StrFind:
      return index == 0 ? types.int_type() : nullptr;
    default:
      return nullptr;
  }
}

bool run_builtin(Interpreter& vm, BuiltinId id, std::uint32_t* args, std::uint8_t* args_valid,
                 std::int32_t argc, std::uint32_t* result, std::uint8_t* result_valid) {
  if (id == BuiltinId::GeoOp) return geo_op(vm, args, result, result_valid);
  // Value arguments must be valid.
  for (int k = 0; k < argc; ++k) {
    const Arg a = arg(args, args_valid, k);
    if (a.count < 0 && !a.value_valid) {
      vm.fail(krl::Err::ValueInvalid,
              "argument " + std::to_string(k + 1) + " of " + std::string(builtin_name(id)));
      return false;
    }
  }
  const auto real_result = [&](double v) {
    *result = cell_of(static_cast<float>(v));
    *result_valid = 1;
    return true;
  };
  const auto int_result = [&](std::int64_t v) {
    *result = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
    *result_valid = 1;
    return true;
  };
  const auto bool_result = [&](bool v) {
    *result = v ? 1 : 0;
    *result_valid = 1;
    return true;
  };
  const auto r = [&](int k) { return static_cast<double>(real_of(args[2 * k])); };
  const auto domain = [&](const char* what) {
    vm.fail(krl::Err::MathDomain, what);
    return false;
  };
  switch (id) {
    case BuiltinId::SetKrlMsg: {
      const Arg kind = arg(args, args_valid, 0), msg = arg(args, args_valid, 1),
                pars = arg(args, args_valid, 2);
      return int_result(set_krlmsg(vm, kind.value, static_cast<std::int32_t>(msg.value),
                                   static_cast<std::int32_t>(pars.value), pars.count,
                                   arg(args, args_valid, 3)));
    }
    case BuiltinId::SetKrlDlg: {
      const Arg msg = arg(args, args_valid, 0), pars = arg(args, args_valid, 1),
                keys = arg(args, args_valid, 2);
      return int_result(set_krldlg(vm, static_cast<std::int32_t>(msg.value),
                                   static_cast<std::int32_t>(pars.value), pars.count,
                                   static_cast<std::int32_t>(keys.value), keys.count));
    }
    case BuiltinId::ExistsKrlDlg: {
      // TRUE while the dialog is open; once answered FALSE with the soft key number (1..7) in
      // the OUT parameter; FALSE with 0 for a dialog that is gone unanswered (cleared, reset).
      const system::MessageWindow* w = vm.message_window();
      std::int32_t key = 0;
      const system::DialogState st = w ? w->dialog_state(static_cast<std::int32_t>(args[0]), &key)
                                       : system::DialogState::Unknown;
      if (st == system::DialogState::Open) return bool_result(true);
      if (!set_int_arg(vm, arg(args, args_valid, 1), key)) {
        vm.fail(krl::Err::CodegenInternal, "EXISTS_KRLDLG answer argument");
        return false;
      }
      return bool_result(false);
    }
    case BuiltinId::ExistsKrlMsg: {
      const system::MessageWindow* w = vm.message_window();
      return bool_result(w && w->exists(static_cast<std::int32_t>(args[0])));
    }
    case BuiltinId::ClearKrlMsg: {
      system::MessageWindow* w = vm.message_window();
      if (w == nullptr) return bool_result(false);
      const auto h = static_cast<std::int32_t>(args[0]);
      if (h == -1 || h == -99) {
        // All messages of the programs (-1) or all user messages (-99): every message that did
        // not come from the controller itself (runtime errors carry a KRL error number).
        std::vector<std::int32_t> handles;
        for (const system::Message& m : w->messages()) {
          if (m.number < 8000 || m.number > 9999) handles.push_back(m.handle);
        }
        for (std::int32_t x : handles) w->remove(x);
        return bool_result(true);
      }
      return bool_result(w->remove(h));
    }
    case BuiltinId::VarState: {
      // VAR_STATE: #DECLARED, #INITIALIZED, #UNKNOWN (ordinals 1, 2, 3 in $OPERATE.DAT).
      const std::string path = string_arg(vm, arg(args, args_valid, 0));
      const Interpreter::Resolved res = vm.resolve(path);
      if (!res.found) return int_result(3);
      bool all = res.count > 0;
      for (std::uint32_t k = 0; k < res.count && all; ++k) {
        const std::uint8_t* v =
            vm.valid_at(res.addr >= 0 ? res.addr + static_cast<std::int32_t>(k)
                                      : res.addr - static_cast<std::int32_t>(k));
        all = v != nullptr && *v != 0;
      }
      return int_result(all ? 2 : 1);
    }
    case BuiltinId::GetSigInf: {
      // SIGINF {TYP, DTYP, IDX, LEN} (manual 5.3.2); ordinals of SIG_TYP IN,OUT,INV and
      // SIG_DTYP SYSI,SYSB,USRI,USRB as declared in $OPERATE.DAT.
      std::string name = string_arg(vm, arg(args, args_valid, 0));
      for (char& ch : name) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      const SignalInfo* found = nullptr;
      for (const SignalInfo& si : vm.image().signals) {
        if (si.name == name) found = &si;
      }
      result[0] = found ? (found->output ? 2u : 1u) : 3u;
      result[1] =
          found ? (found->system ? (found->width > 1 ? 1u : 2u) : (found->width > 1 ? 3u : 4u))
                : 2u;
      result[2] = found ? found->first : 0u;
      result[3] = found ? found->width : 0u;
      for (int k = 0; k < 4; ++k) result_valid[k] = 1;
      return true;
    }
    case BuiltinId::AbsI: {
      const auto v = static_cast<std::int32_t>(args[0]);
      return int_result(v < 0 ? -static_cast<std::int64_t>(v) : v);
    }
    case BuiltinId::AbsR:
      return real_result(std::fabs(r(0)));
    case BuiltinId::Sqrt:
      if (r(0) < 0) return domain("SQRT of a negative value");
      return real_result(std::sqrt(r(0)));
    case BuiltinId::Sin:
      return real_result(std::sin(r(0) * kDeg));
    case BuiltinId::Cos:
      return real_result(std::cos(r(0) * kDeg));
    case BuiltinId::Tan: {
      // TAN is not defined at odd multiples of 90 degrees.
      const double q = std::fmod(std::fabs(r(0)), 180.0);
      if (std::fabs(q - 90.0) < 1e-9) return domain("TAN at an odd multiple of 90 degrees");
      return real_result(std::tan(r(0) * kDeg));
    }
    case BuiltinId::Acos:
      if (r(0) < -1.0 || r(0) > 1.0) return domain("ACOS outside -1..+1");
      return real_result(std::acos(r(0)) / kDeg);
    case BuiltinId::Atan2: {
      // ATAN2(Y, X) in 0..360 degrees, as in the manual's examples.
      if (r(0) == 0.0 && r(1) == 0.0) return domain("ATAN2(0, 0)");
      double d = std::atan2(r(0), r(1)) / kDeg;
      if (d < 0) d += 360.0;
      return real_result(d);
    }
    case BuiltinId::StrDeclLen: {
      const Arg a = arg(args, args_valid, 0);
      return int_result(a.count < 0 ? 1 : a.count);
    }
    case BuiltinId::StrLen:
      return int_result(static_cast<std::int64_t>(string_arg(vm, arg(args, args_valid, 0)).size()));
    case BuiltinId::StrClear:
      return bool_result(set_string(vm, arg(args, args_valid, 0), ""));
    case BuiltinId::StrAdd: {
      const Arg dst = arg(args, args_valid, 0);
      const std::string s = string_arg(vm, dst) + string_arg(vm, arg(args, args_valid, 1));
      if (s.size() > kMaxStringAdd || !set_string(vm, dst, s)) return int_result(0);
      return int_result(static_cast<std::int64_t>(s.size()));
    }
    case BuiltinId::StrFind: {
      const auto start = static_cast<std::int32_t>(args[0]);
      std::string hay = string_arg(vm, arg(args, args_valid, 1));
      std::string needle = string_arg(vm, arg(args, args_valid, 2));
      if (!case_sensitive(vm, args[6])) {
        for (char& c : hay) c = upper(c);
        for (char& c : needle) c = upper(c);
      }
      if (start < 1 || needle.empty()) return int_result(0);
      const std::size_t pos = hay.find(needle, static_cast<std::size_t>(start - 1));
      return int_result(pos == std::string::npos ? 0 : static_cast<std::int64_t>(pos) + 1);
    }
    case BuiltinId::StrComp: {
      std::string a = string_arg(vm, arg(args, args_valid, 0));
      std::string b = string_arg(vm, arg(args, args_valid, 1));
      if (!case_sensitive(vm, args[4])) {
        for (char& c : a) c = upper(c);
        for (char& c : b) c = upper(c);
      }
      return bool_result(a == b);
    }
    case BuiltinId::StrCopy: {
      const std::string s = string_arg(vm, arg(args, args_valid, 1));
      return bool_result(set_string(vm, arg(args, args_valid, 0), s));
    }
    case BuiltinId::None:
    case BuiltinId::GeoOp:
      break;
  }
  vm.fail(krl::Err::NotExecutedYet, "builtin " + std::string(builtin_name(id)));
  return false;
}

}  // namespace krcell::vm
