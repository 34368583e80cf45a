// CALL_HOST: functions of the host and plugins (vm/host_functions.h), and variable writes from
// outside the program (ProgramRun::write_variable, HostReply::writes).
#include <bit>
#include <cmath>
#include <string>

#include "krl/source.h"
#include "krl/symbols.h"
#include "krl/types.h"
#include "vm/builtins.h"
#include "vm/interpreter.h"
#include "vm/value_text.h"

namespace krcell::vm {

std::vector<std::string> host_prototypes(const HostFunctions& fns) {
  std::vector<std::string> out;
  for (const auto& f : fns) {
    if (f) out.push_back(f->prototype());
  }
  return out;
}

namespace {

/// NAME of "EXTFCT INT NAME(...)" / "EXT NAME(...)", upper case, read as the checker reads it.
std::string prototype_name(const std::string& proto) {
  krl::ProtoSpelling ps;
  return krl::parse_prototype(proto, ps) ? krl::to_upper_ascii(ps.name) : std::string();
}

}  // namespace

void Interpreter::bind_host_functions(const HostFunctions& fns) {
  hosts_.assign(img_.host_calls.size(), nullptr);
  for (const auto& f : fns) {
    if (!f) continue;
    const std::string name = prototype_name(f->prototype());
    for (std::size_t i = 0; i < img_.host_calls.size(); ++i) {
      if (img_.host_calls[i].name == name) hosts_[i] = f;
    }
  }
}

void Interpreter::cancel_host() noexcept {
  if (host_pending_ >= 0 && static_cast<std::size_t>(host_pending_) < hosts_.size() &&
      hosts_[static_cast<std::size_t>(host_pending_)]) {
    hosts_[static_cast<std::size_t>(host_pending_)]->cancel();
  }
  host_pending_ = -1;
}

bool Interpreter::write_text(std::string_view path, std::string_view value, std::string& error) {
  const Resolved r = resolve(path);
  if (!r.found || r.type == nullptr) {
    error = "unknown variable " + std::string(path);
    return false;
  }
  if (const StaticVar* in = img_.find_static("$IN"); in && r.addr < 0) {
    const auto first = static_cast<std::uint32_t>(~r.addr);
    if (first >= in->first && first < in->first + in->count) {
      error = "inputs cannot be written";
      return false;
    }
  }
  std::vector<CellWrite> writes;
  if (!parse_value_text(value, r.type, writes, error)) return false;
  for (const CellWrite& w : writes) {
    // Stack addresses grow upwards, static addresses are ~index.
    const auto off = static_cast<std::int32_t>(w.offset);
    const std::int32_t addr = r.addr >= 0 ? r.addr + off : r.addr - off;
    *cell_at(addr) = w.bits;
    *valid_at(addr) = w.valid ? 1 : 0;
    note_write(addr);
  }
  return true;
}

bool Interpreter::host_call(std::int32_t index, const std::uint32_t* args, std::int32_t nargs,
                            std::uint32_t* result, std::uint8_t* result_valid) {
  const Image::HostCall& hc = img_.host_calls[static_cast<std::size_t>(index)];
  HostFunction* fn = static_cast<std::size_t>(index) < hosts_.size()
                         ? hosts_[static_cast<std::size_t>(index)].get()
                         : nullptr;
  if (fn == nullptr) {
    fail(krl::Err::HostFunctionMissing, hc.name);
    return false;
  }
  HostReply reply;
  if (host_pending_ == index && host_depth_ == frames_.size()) {
    reply = fn->poll();
  } else if (host_pending_ >= 0) {
    fail(krl::Err::HostFunctionFailed, hc.name + ": another call of the cell is still running");
    return false;
  } else {
    std::vector<HostValue> in;
    in.reserve(static_cast<std::size_t>(nargs));
    for (std::int32_t k = 0; k < nargs; ++k) {
      const std::uint32_t v = args[2 * k];
      HostValue hv;
      hv.kind = hc.params[static_cast<std::size_t>(k)];
      switch (hv.kind) {
        case HostValue::Kind::Int:
        case HostValue::Kind::Char:
          hv.i = static_cast<std::int32_t>(v);
          break;
        case HostValue::Kind::Real:
          hv.r = std::bit_cast<float>(v);
          break;
        case HostValue::Kind::Bool:
          hv.b = v != 0;
          break;
        case HostValue::Kind::String:
          hv.s = string_at(*this, static_cast<std::int32_t>(v),
                           static_cast<std::int32_t>(args[2 * k + 1]));
          break;
      }
      in.push_back(std::move(hv));
    }
    reply = fn->call(in);
  }
  switch (reply.status) {
    case HostReply::Status::Pending:
      host_pending_ = index;
      host_depth_ = frames_.size();
      status_ = RunStatus::Host;
      return false;
    case HostReply::Status::Error:
      host_pending_ = -1;
      fail(krl::Err::HostFunctionFailed,
           hc.name + ": " + (reply.error ? std::to_string(reply.error) + " " : "") + reply.text);
      return false;
    case HostReply::Status::Done:
      break;
  }
  host_pending_ = -1;
  for (const auto& [path, value] : reply.writes) {
    std::string why;
    if (!write_text(path, value, why)) {
      fail(krl::Err::HostFunctionFailed, hc.name + ": writing " + path + ": " + why);
      return false;
    }
  }
  if (hc.function) {
    switch (hc.ret) {
      case HostValue::Kind::Real:
        *result = std::bit_cast<std::uint32_t>(static_cast<float>(
            reply.value.kind == HostValue::Kind::Real ? reply.value.r : reply.value.i));
        break;
      case HostValue::Kind::Bool:
        *result = (reply.value.kind == HostValue::Kind::Bool ? reply.value.b : reply.value.i != 0)
                      ? 1
                      : 0;
        break;
      default:
        *result = static_cast<std::uint32_t>(
            reply.value.kind == HostValue::Kind::Real
                ? static_cast<std::int32_t>(std::lround(reply.value.r))
                : (reply.value.kind == HostValue::Kind::Bool ? (reply.value.b ? 1 : 0)
                                                             : reply.value.i));
        break;
    }
    *result_valid = 1;
  }
  return true;
}

bool Interpreter::digin_read(std::int32_t ch, Ref cell) {
  if (digin_ == nullptr) return true;
  if (digin_pending_ != ch) {
    std::uint32_t ticket = 0;
    if (!digin_->digin_request(ch, ticket)) return true;  // not served: the cell as it is
    digin_pending_ = ch;
    digin_ticket_ = ticket;
  }
  std::int32_t value = 0;
  bool valid = false;
  if (!digin_->digin_poll(ch, digin_ticket_, value, valid)) {
    status_ = RunStatus::Host;
    return false;
  }
  digin_pending_ = 0;
  const auto i = static_cast<std::size_t>(~cell);
  statics_[i] = static_cast<std::uint32_t>(value);
  statics_valid_[i] = valid ? 1 : 0;
  return true;
}

}  // namespace krcell::vm
