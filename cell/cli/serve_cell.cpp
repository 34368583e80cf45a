#include "serve_cell.h"

#include <algorithm>
#include <bit>
#include <fstream>
#include <iostream>
#include <sstream>

#include "krl/frontend.h"

namespace krcell::cli::serve {

HostIo::HostIo(io::PluginHost& host, const vm::Image& image, system::RobotTimeNs time_offset,
               const std::vector<std::int8_t>& forced)
    : host_(host), offset_(time_offset), forced_(forced) {
  in_ = image.find_static("$IN");
  out_ = image.find_static("$OUT");
  anin_ = image.find_static("$ANIN");
  anout_ = image.find_static("$ANOUT");
}

void HostIo::inputs(vm::ProgramRun& run) {
  host_.exchange_inputs(io::RobotTime(offset_ + run.now()), image_);
  auto& cells = run.interpreter_mut().statics();
  auto& valid = run.interpreter_mut().statics_valid();
  const int n = std::min<int>(image_.in_count(), static_cast<int>(in_->count));
  for (int i = 1; i <= n; ++i) {
    const std::int8_t f = static_cast<std::size_t>(i) < forced_.size() ? forced_[i] : -1;
    cells[in_->first + static_cast<std::uint32_t>(i) - 1] = f >= 0 ? f : image_.in(i) ? 1 : 0;
    valid[in_->first + static_cast<std::uint32_t>(i) - 1] = f >= 0 || image_.in_valid(i) ? 1 : 0;
  }
  for (int ch = 1; ch <= static_cast<int>(anin_->count); ++ch) {
    const float v = image_.anin(ch);
    cells[anin_->first + static_cast<std::uint32_t>(ch) - 1] = std::bit_cast<std::uint32_t>(v);
    valid[anin_->first + static_cast<std::uint32_t>(ch) - 1] = image_.anin_valid(ch) ? 1 : 0;
  }
}

void HostIo::outputs(vm::ProgramRun& run) {
  const auto& cells = run.interpreter().statics();
  const int n = std::min<int>(image_.out_count(), static_cast<int>(out_->count));
  for (int i = 1; i <= n; ++i) {
    image_.set_out(i, cells[out_->first + static_cast<std::uint32_t>(i) - 1] != 0);
  }
  for (int ch = 1; ch <= static_cast<int>(anout_->count); ++ch) {
    image_.set_anout(
        ch, std::bit_cast<float>(cells[anout_->first + static_cast<std::uint32_t>(ch) - 1]));
  }
  host_.exchange_outputs(io::RobotTime(offset_ + run.now()), image_);
}

bool HostIo::digin_request(int ch, std::uint32_t& ticket) {
  if (!host_.digin_available(ch)) return false;
  ticket = image_.request_digin(ch);
  return true;
}

bool HostIo::digin_poll(int ch, std::uint32_t ticket, std::int32_t& value, bool& valid) {
  if (!image_.digin_done(ch, ticket)) return false;
  const io::DiginWord w = image_.digin(ch);
  value = w.value;
  valid = w.valid;
  return true;
}

std::optional<fs::path> find_program(const fs::path& robot_dir, const std::string& name) {
  for (const fs::path& d : {robot_dir / "Program", robot_dir}) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& e : fs::recursive_directory_iterator(d, ec)) {
      const fs::path& p = e.path();
      if (krl::iequals(p.stem().string(), name) && krl::iequals(p.extension().string(), ".SRC")) {
        return p;
      }
    }
  }
  return std::nullopt;
}

namespace {

bool krl_file(const fs::path& p) {
  const std::string ext = p.extension().string();
  return krl::iequals(ext, ".SRC") || krl::iequals(ext, ".DAT") || krl::iequals(ext, ".SUB");
}

// Every KRL file of the robot directory except the program and its data list (load() adds
// those itself): the controller links all modules of R1.
std::vector<std::string> robot_modules(const fs::path& robot_dir, const fs::path& main_file) {
  std::vector<std::string> modules;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(robot_dir, ec)) {
    const fs::path& p = e.path();
    if (!e.is_regular_file() || !krl_file(p)) continue;
    if (krl::iequals(p.stem().string(), main_file.stem().string()) &&
        p.parent_path() == main_file.parent_path()) {
      continue;
    }
    modules.push_back(p.string());
  }
  std::sort(modules.begin(), modules.end());
  return modules;
}

std::optional<std::string> read_text(const fs::path& p, std::size_t limit) {
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  if (ec || size > limit) return std::nullopt;
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string upper(std::string s) {
  for (char& ch : s)
    if (ch >= 'a' && ch <= 'z') ch = static_cast<char>(ch - 'a' + 'A');
  return s;
}

}  // namespace

struct Cell::Loaded {
  std::unique_ptr<krl::CheckResult> checked;
  krl::DiagnosticSink compile_diags;
  std::unique_ptr<vm::ProgramRun> run;
  std::unique_ptr<HostIo> io;
};

Cell::Cell(fs::path robot_dir, vm::RunOptions options, io::PluginHost& host)
    : robot_dir_(std::move(robot_dir)), options_(std::move(options)), host_(host) {}

Cell::~Cell() = default;

system::RobotTimeNs Cell::now() const {
  return offset_ + (run_ != nullptr ? run_->now() : 0);
}

bool Cell::select(const fs::path& main_file, std::string& error, std::ostream* diag) {
  // The new program reads the data lists from the files: write the current values first.
  if (run_ != nullptr) run_->flush();
  auto next = std::make_unique<Loaded>();
  next->run = vm::ProgramRun::load(main_file.string(), robot_modules(robot_dir_, main_file),
                                   next->checked, next->compile_diags, host_.krl_functions());
  std::vector<std::string> lines;
  if (next->checked) {
    for (const krl::Diagnostic& d : next->checked->user_diagnostics())
      lines.push_back(krl::format_diagnostic(next->checked->sources, d));
    for (const krl::Diagnostic& d : next->compile_diags.sorted())
      lines.push_back(krl::format_diagnostic(next->checked->sources, d));
  }
  if (diag != nullptr)
    for (const std::string& l : lines) *diag << l << "\n";
  if (!next->run) {
    error.clear();
    for (const std::string& l : lines)
      if (l.find(": error ") != std::string::npos) {
        error = l;
        break;
      }
    if (error.empty()) error = main_file.string() + ":1:1: error: the program does not compile";
    return false;
  }
  vm::RunOptions o = options_;
  if (run_ != nullptr) {
    o.mode_op = run_->mode_op();
    if (run_->motion() != nullptr) o.start_axes = run_->motion()->state().axes;
  }
  const system::RobotTimeNs offset = now();
  next->io = std::make_unique<HostIo>(host_, next->run->image(), offset, forced_in_);
  o.io = next->io.get();
  if (!next->run->begin(o)) {
    error = main_file.string() + ": " + next->run->error().message();
    return false;
  }
  if (run_ != nullptr) {
    next->run->set_override(run_->override_percent());
    // Acknowledgement messages stay in the window until acknowledged.
    for (const system::Message& m : run_->message_window().messages()) {
      if (m.kind == system::MessageKind::Ack && !m.acknowledged && !m.clear_on_reset)
        next->run->message_window_mut().add(m.kind, m.number, m.source, 0, m.text);
    }
    run_->cancel();
    run_->flush();
  }
  offset_ = offset;
  loaded_ = std::move(next);
  run_ = loaded_->run.get();
  io_ = loaded_->io.get();
  program_ = upper(main_file.stem().string());
  main_file_ = main_file;
  ++generation_;
  return true;
}

std::vector<ModuleFile> Cell::program_text() const {
  std::vector<ModuleFile> out;
  if (program_.empty()) return out;
  constexpr std::size_t kLimit = 1 << 20;
  auto add = [&](const fs::path& p) {
    if (auto text = read_text(p, kLimit)) {
      std::string name = upper(p.stem().string());
      if (krl::iequals(p.extension().string(), ".DAT")) name += ".DAT";
      out.push_back({name, p.string(), std::move(*text)});
    }
  };
  std::vector<fs::path> own, others;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(main_file_.parent_path(), ec)) {
    const fs::path& p = e.path();
    if (!e.is_regular_file() || !krl_file(p)) continue;
    if (krl::iequals(p.stem().string(), main_file_.stem().string()) &&
        p.parent_path() == main_file_.parent_path())
      own.push_back(p);
    else
      others.push_back(p);
  }
  // .SRC before .DAT, then by path.
  auto order = [](const fs::path& a, const fs::path& b) {
    const bool ad = krl::iequals(a.extension().string(), ".DAT");
    const bool bd = krl::iequals(b.extension().string(), ".DAT");
    if (a.stem() != b.stem()) return a.string() < b.string();
    return ad != bd ? bd : a.string() < b.string();
  };
  std::sort(own.begin(), own.end(), order);
  std::sort(others.begin(), others.end(), order);
  for (const fs::path& p : own) add(p);
  for (const fs::path& p : others) add(p);
  return out;
}

void Cell::force_input(std::uint32_t index, bool value) {
  if (index >= forced_in_.size()) return;
  forced_in_[index] = value ? 1 : 0;
  vm::InputEvent ev;
  ev.index = index;
  ev.value = value ? 1.0f : 0.0f;
  if (run_ != nullptr) run_->inject_input(ev);  // visible in this tick already
}

void Cell::shutdown() {
  if (run_ == nullptr) return;
  run_->stop();
  run_->flush();
}

void Cell::unload() {
  offset_ = now();
  run_ = nullptr;
  io_ = nullptr;
  loaded_.reset();
}

}  // namespace krcell::cli::serve
