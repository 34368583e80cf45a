// `krcell edit`: command-line front of the editor tools.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "edit/commands.h"
#include "edit/hotedit.h"
#include "edit/hotedit_online.h"
#include "edit/limits.h"
#include "edit/limits_recorder.h"
#include "edit/usage.h"
#include "system/atomic_file.h"

namespace krcell::edit {

namespace {

struct CliCommon {
  std::string file;
  std::string lines, motions, tool, base;
  bool quiet = false;
  CommonOptions opt;
};

Frame parse_frame_option(const std::string& name, const std::string& s) {
  Frame f;
  std::string t = s;
  while (!t.empty() && t.front() == ' ') t.erase(0, 1);
  if (!t.empty() && t.front() == '{') {
    std::string why;
    std::optional<Aggregate> a = parse_aggregate(t, 0, &why);
    if (!a || a->end != t.size())
      throw EditError(Errc::BadOption, Where{name}, "'" + s + "': " + (a ? "text after '}'" : why));
    AggregateEditor ed(t, *a);
    for (const AggField& fl : a->fields) {
      static const std::string ok = "XYZABC";
      if (fl.name.size() != 1 || ok.find(fl.name) == std::string::npos || !ed.number(fl.name))
        throw EditError(Errc::BadOption, Where{name}, "'" + s + "': component " + fl.name);
    }
    f = Frame{ed.number("X").value_or(0), ed.number("Y").value_or(0), ed.number("Z").value_or(0),
              ed.number("A").value_or(0), ed.number("B").value_or(0), ed.number("C").value_or(0)};
    return f;
  }
  std::vector<double> v;
  std::stringstream ss(t);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::optional<double> d = parse_number(item);
    if (!d) throw EditError(Errc::BadOption, Where{name}, "'" + s + "': number expected");
    v.push_back(*d);
  }
  if (v.size() != 6)
    throw EditError(Errc::BadOption, Where{name}, "'" + s + "': six values X,Y,Z,A,B,C expected");
  return Frame{v[0], v[1], v[2], v[3], v[4], v[5]};
}

template <class T>
std::pair<T, T> parse_range(const std::string& name, const std::string& s) {
  const auto dash = s.find('-', 1);
  const std::optional<double> a = parse_number(s.substr(0, dash));
  const std::optional<double> b = dash == std::string::npos ? a : parse_number(s.substr(dash + 1));
  if (!a || !b || *a < 1 || *b < *a || *a != std::floor(*a) || *b != std::floor(*b))
    throw EditError(Errc::BadOption, Where{name}, "'" + s + "': a range A-B of positive integers");
  return {static_cast<T>(*a), static_cast<T>(*b)};
}

std::vector<int> parse_axes(const std::string& s) {
  std::vector<int> out;
  if (s.empty()) return out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::optional<double> d = parse_number(item);
    if (!d || *d < 1 || *d > kLimitAxes || *d != std::floor(*d))
      throw EditError(Errc::BadOption, Where{"--axes"}, "'" + s + "': axis numbers 1..12");
    out.push_back(static_cast<int>(*d));
  }
  return out;
}

void add_common(CLI::App* sub, CliCommon& c) {
  sub->add_option("file", c.file, "the .SRC file")->required();
  sub->add_option("--lines", c.lines, "motions whose block starts in lines A-B");
  sub->add_option("--motions", c.motions, "motions I-J by index (1-based)");
  sub->add_flag("--dry-run", c.opt.dry_run, "print a unified diff, write nothing");
  sub->add_option("--robot", c.opt.robot, "robot model (default kr6-2)");
  sub->add_option("--robots-dir", c.opt.robots_dir, "directory of robot model files");
  sub->add_option("--tool", c.tool, "$TOOL for the kinematics: X,Y,Z,A,B,C");
  sub->add_option("--base", c.base, "$BASE for the kinematics: X,Y,Z,A,B,C");
  sub->add_option("--config", c.opt.config_dat, "$CONFIG.DAT with TOOL_DATA/BASE_DATA");
  sub->add_option("--with", c.opt.context, "more files of the program for the check");
  sub->add_flag("--allow-input-errors", c.opt.allow_input_errors,
                "edit even if the input already has check errors");
  sub->add_flag("-q,--quiet", c.quiet, "print warnings and the summary only");
}

void finish_common(CliCommon& c) {
  if (!c.lines.empty()) c.opt.selection.lines = parse_range<std::uint32_t>("--lines", c.lines);
  if (!c.motions.empty()) c.opt.selection.motions = parse_range<int>("--motions", c.motions);
  if (!c.tool.empty()) c.opt.tool = parse_frame_option("--tool", c.tool);
  if (!c.base.empty()) c.opt.base = parse_frame_option("--base", c.base);
  c.opt.progress = ::isatty(STDERR_FILENO) != 0;
}

std::string read_all(const std::string& path, bool missing_ok = false) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (missing_ok) return {};
    throw EditError(Errc::FileUnreadable, Where{path}, "cannot open");
  }
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void print_report(const Report& r, bool quiet = false) {
  for (const std::string& l : r.lines())
    if (!quiet || l.find(": warning ") != std::string::npos) std::cout << l << "\n";
}

}  // namespace

int edit_main(int argc, char** argv) {
  CLI::App app("krcell edit: program tools of the external editor", "krcell edit");
  app.require_subcommand(1);
  app.set_help_flag("-h,--help", "show this help");
  app.footer(std::string(kEditUsage));
  CliCommon common;
  bool force = false;
  // mirror
  CLI::App* m = app.add_subcommand("mirror", "reflect points in the X-Z plane of $ROBROOT");
  add_common(m, common);
  std::string out;
  m->add_option("--out", out, "write a new program NAME (File - Mirror)");
  m->add_flag("--force", force, "overwrite an existing --out program (and --config-out)");
  std::string config_out;
  m->add_option("--config-out", config_out,
                "also write the mirrored TOOL_DATA/BASE_DATA of --config to this file");
  // shift
  CLI::App* s = app.add_subcommand("shift", "offset points (Manual entry, 2/6-point shift)");
  add_common(s, common);
  std::string in_sys, by, ref2, ref6;
  s->add_option("--in", in_sys, "base, tcp, world or joint");
  s->add_option("--by", by, "X,Y,Z,A,B,C (joint: A1..A6 in degrees)");
  std::string inc_per_deg;
  s->add_option("--inc-per-deg", inc_per_deg,
                "joint: --by gives encoder increments E1..E6; K1,..,K6 increments per degree");
  s->add_option("--ref2", ref2, "2-point reference program");
  s->add_option("--ref6", ref6, "6-point reference program");
  // reverse
  CLI::App* r = app.add_subcommand("reverse", "selected motions in reverse order");
  add_common(r, common);
  std::uint32_t paste_after = 0;
  r->add_option("--paste-after", paste_after, "keep the original, paste the reversed copy after");
  // block-change
  CLI::App* b = app.add_subcommand("block-change", "change motion data of the selected motions");
  add_common(b, common);
  BlockChangeOptions bo;
  double vel_ptp = 0, vel_cp = 0, acc = 0, apo = 0;
  int tool_no = -1, base_no = -1;
  bool cont = false, exact = false;
  CLI::Option* o_vel_ptp = b->add_option("--vel-ptp", vel_ptp, "PTP velocity %");
  CLI::Option* o_vel_cp = b->add_option("--vel-cp", vel_cp, "CP velocity m/s");
  CLI::Option* o_acc = b->add_option("--acc", acc, "acceleration %");
  CLI::Option* o_apo = b->add_option("--apo-dist", apo, "APO_DIST of the motion data");
  CLI::Option* o_tool = b->add_option("--tool-no", tool_no, "tool number (FDAT TOOL_NO)");
  CLI::Option* o_base = b->add_option("--base-no", base_no, "base number (FDAT BASE_NO)");
  CLI::Option* o_cont = b->add_flag("--cont", cont, "approximate positioning");
  b->add_flag("--exact", exact, "exact positioning")->excludes(o_cont);
  b->add_flag("--skip-plain", bo.skip_plain, "leave plain KRL motions (no inline form)");
  // clean
  CLI::App* c = app.add_subcommand("clean", "delete unreferenced points and motion data");
  add_common(c, common);
  // adjust
  CLI::App* a = app.add_subcommand("adjust", "TCP and base adjust");
  add_common(a, common);
  bool tcp = false, base_mode = false;
  std::string from, to;
  int from_no = -1, to_no = -1;
  CLI::Option* o_tcp = a->add_flag("--tcp", tcp, "TCP adjust");
  a->add_flag("--base-adjust", base_mode, "base adjust")->excludes(o_tcp);
  a->add_option("--from", from, "old tool/base frame");
  a->add_option("--to", to, "new tool/base frame");
  CLI::Option* o_from_no = a->add_option("--from-no", from_no, "old tool/base number (--config)");
  CLI::Option* o_to_no = a->add_option("--to-no", to_no, "new tool/base number (--config)");
  // limits
  CLI::App* l = app.add_subcommand("limits", "software limit switches from a recording");
  l->require_subcommand(1);
  std::string recording, machine, axes_s;
  double buffer = 5.0;
  bool l_dry = false;
  CLI::App* ls = l->add_subcommand("set", "set the limits: recorded range +- buffer");
  ls->add_option("--recording", recording, "axis recording file")->required();
  ls->add_option("--machine", machine, "$MACHINE.DAT-like file")->required();
  ls->add_option("--axes", axes_s, "axes 1..12 (default: all recorded)");
  ls->add_option("--buffer", buffer, "buffer in degrees (default 5, as the manual)");
  ls->add_flag("--dry-run", l_dry, "print a diff, write nothing");
  CLI::App* lrec = l->add_subcommand("record", "record the axis ranges of program runs");
  std::string rec_out, rec_robot = "kr6-2", rec_robots_dir;
  std::vector<std::string> rec_programs, rec_with, rec_traces;
  double rec_max_time = 3600;
  bool rec_append = false;
  lrec->add_option("--out", rec_out, "axis recording file to write")->required();
  lrec->add_option("programs", rec_programs, "programs (.SRC) to run in-process");
  lrec->add_option("--with", rec_with, "further modules of every program ($CONFIG.DAT, ...)");
  lrec->add_option("--trace", rec_traces, "`krcell run --trace` CSV files instead of runs");
  lrec->add_option("--robot", rec_robot, "robot model (default kr6-2)");
  lrec->add_option("--robots-dir", rec_robots_dir, "robot models directory");
  lrec->add_option("--max-time", rec_max_time, "robot-time limit per program, s (default 3600)");
  lrec->add_flag("--append", rec_append, "join with the ranges already in --out");
  CLI::App* lr = l->add_subcommand("reset", "restore the saved limits");
  lr->add_option("--machine", machine, "$MACHINE.DAT-like file")->required();
  lr->add_option("--axes", axes_s, "axes 1..12 (default: all saved)");
  lr->add_flag("--dry-run", l_dry, "print a diff, write nothing");

  // hotedit (online, over DDS)
  CLI::App* h = app.add_subcommand("hotedit", "HotEdit: correct a point of a running cell");
  HotEditRemote hr;
  std::string h_system, h_offset;
  h->add_option("point", hr.point, "data-list point, e.g. XP3");
  h->add_option("--cell", hr.cell, "cell name")->required();
  h->add_option("--robot", hr.robot, "robot name (default: from --config, else R1)");
  h->add_option("--config", hr.config, "cell config (its dds: section)");
  h->add_option("--domain", hr.domain, "DDS domain (default 0)");
  h->add_option("--discovery-server", hr.discovery_server, "host:port[;host:port]");
  h->add_option("--security", hr.security_dir, "DDS Security directory");
  h->add_option("--identity", hr.identity, "security identity (default operator)");
  h->add_flag("--localhost", hr.localhost_only, "UDP on 127.0.0.1 only");
  h->add_option("--timeout-ms", hr.timeout_ms, "wait for the reply (default 5000)");
  h->add_option("--system", h_system, "BASE, TCP, WORLD or TTS");
  h->add_option("--offset", h_offset, "X,Y,Z,A,B,C (mm, deg; TTS: X,Y,Z)");
  h->add_flag("--undo", hr.undo, "undo the corrections of POINT (none: all) not yet saved");
  h->add_flag("--save", hr.save, "write the corrected points into the .DAT");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << kEditUsage;
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {
      std::cout << kEditUsage;
      return 0;
    }
    std::cerr << "krcell edit: " << e.what() << "\nRun 'krcell edit --help' for usage.\n";
    return 2;
  }

  try {
    if (h->parsed()) {
      if (hr.undo && hr.save)
        throw EditError(Errc::BadOption, Where{"hotedit"}, "--undo or --save, not both");
      if (!hr.undo && !hr.save) {
        if (hr.point.empty() || h_system.empty() || h_offset.empty())
          throw EditError(Errc::BadOption, Where{"hotedit"},
                          "POINT, --system and --offset are needed (or --undo / --save)");
        hr.value = h_system + " " + h_offset;
        std::string why;
        if (!parse_hotedit_value(hr.value, why))
          throw EditError(Errc::BadOption, Where{"hotedit"}, why);
      }
#ifdef KRCELL_EDIT_WITH_DDS
      return hotedit_remote(hr);
#else
      throw EditError(Errc::Unsupported, Where{"hotedit"},
                      "this krcell is built without DDS (KRCELL_WITH_DDS=OFF)");
#endif
    }
    if (lrec->parsed()) {
      AxisRecording rec;
      if (rec_append) {
        const std::string old = read_all(rec_out, true);
        if (!old.empty()) rec = parse_recording(rec_out, old);
      }
      if (rec_programs.empty() && rec_traces.empty())
        throw EditError(Errc::BadOption, Where{"limits record"}, "give programs or --trace files");
      if (!rec_programs.empty()) {
        std::vector<RecordRun> runs;
        for (const std::string& p : rec_programs) runs.push_back(RecordRun{p, rec_with});
        merge_recording(rec, record_programs(runs, rec_robot, rec_robots_dir, rec_max_time),
                        rec_out);
      }
      for (const std::string& t : rec_traces)
        merge_recording(rec, ranges_from_trace(t, read_all(t)), t);
      std::string what;
      if (auto ec = system::write_file_atomically(rec_out, format_recording(rec), &what))
        throw EditError(Errc::WriteFailed, Where{rec_out}, what + ": " + ec.message());
      std::cout << "limits record: " << rec.samples << " samples -> " << rec_out << "\n";
      for (int i = 0; i < kLimitAxes; ++i)
        if (rec.axes[i].set)
          std::cout << "  " << (i < 6 ? "A" : "E") << (i % 6) + 1 << " "
                    << format_real(rec.axes[i].min) << " .. " << format_real(rec.axes[i].max)
                    << "\n";
      return 0;
    }
    if (l->parsed()) {
      Report rep;
      const std::vector<int> axes = parse_axes(axes_s);
      const std::string mtext = read_all(machine);
      const std::string bpath = limits_backup_path(machine);
      const std::string btext = read_all(bpath, true);
      LimitsResult res;
      if (ls->parsed()) {
        const AxisRecording rec = parse_recording(recording, read_all(recording));
        res = set_limits(machine, mtext, btext, rec, axes, buffer, rep);
      } else {
        res = reset_limits(machine, mtext, btext, axes, rep);
      }
      print_report(rep);
      if (l_dry) {
        std::vector<Edit> whole{{0, mtext.size(), res.machine_text}};
        std::cout << unified_diff("a/" + machine, "b/" + machine, mtext, whole);
        return 0;
      }
      if (res.machine_text != mtext) {
        std::string what;
        // The backup first: the originals are saved before the limits change.
        if (!res.backup_text.empty()) {
          if (auto ec = system::write_file_atomically(bpath, res.backup_text, &what))
            throw EditError(Errc::WriteFailed, Where{bpath}, what + ": " + ec.message());
        }
        if (auto ec = system::write_file_atomically(machine, res.machine_text, &what))
          throw EditError(Errc::WriteFailed, Where{machine}, what + ": " + ec.message());
      }
      if (res.backup_text.empty() && !btext.empty()) {
        std::error_code ec;
        std::filesystem::remove(bpath, ec);
        if (ec) throw EditError(Errc::WriteFailed, Where{bpath}, "remove: " + ec.message());
      }
      std::cout << (rep.changes()
                        ? "limits: " + std::to_string(rep.changes()) + " value(s) changed\n"
                        : std::string("limits: nothing changed\n"));
      return 0;
    }

    finish_common(common);
    std::unique_ptr<Program> prog = Program::load(common.file, true);
    Report rep;
    Context ctx(*prog, common.opt, rep);
    // The geometric commands need the robot model: a bad --robot is their error even when no
    // point needs the kinematics. The others do not read it.
    if (m->parsed() || s->parsed() || a->parsed()) ctx.model();
    Outputs outs;
    std::string name;
    if (m->parsed()) {
      name = "mirror";
      mirror(ctx, MirrorOptions{out, force, config_out}, outs);
    } else if (s->parsed()) {
      name = "shift";
      ShiftOptions so;
      const int modes = !in_sys.empty() + !ref2.empty() + !ref6.empty();
      if (modes != 1)
        throw EditError(Errc::BadOption, Where{"shift"}, "give one of --in, --ref2, --ref6");
      so.ref2 = ref2;
      so.ref6 = ref6;
      if (!in_sys.empty()) {
        if (by.empty()) throw EditError(Errc::BadOption, Where{"shift"}, "--by is missing");
        const Frame f = parse_frame_option("--by", by);
        if (in_sys == "base") {
          so.system = ShiftSystem::Base;
        } else if (in_sys == "tcp") {
          so.system = ShiftSystem::Tcp;
        } else if (in_sys == "world") {
          so.system = ShiftSystem::World;
        } else if (in_sys == "joint") {
          so.system = ShiftSystem::Joint;
          so.joint = {f.x, f.y, f.z, f.a, f.b, f.c};
          if (!inc_per_deg.empty()) {
            const Frame k = parse_frame_option("--inc-per-deg", inc_per_deg);
            so.joint = joint_from_increments({f.x, f.y, f.z, f.a, f.b, f.c},
                                             {k.x, k.y, k.z, k.a, k.b, k.c});
            rep.note("shift: increments E1..E6 as degrees: " + format_real(so.joint[0]) + ", " +
                     format_real(so.joint[1]) + ", " + format_real(so.joint[2]) + ", " +
                     format_real(so.joint[3]) + ", " + format_real(so.joint[4]) + ", " +
                     format_real(so.joint[5]));
          }
        } else {
          throw EditError(Errc::BadOption, Where{"--in"},
                          "'" + in_sys + "': base, tcp, world, joint");
        }
        if (!inc_per_deg.empty() && so.system != ShiftSystem::Joint)
          throw EditError(Errc::BadOption, Where{"--inc-per-deg"}, "only with --in joint");
        so.offset = f;
        if (so.system == ShiftSystem::Tcp && f.x != 0)
          rep.note("shift: X of a TCP offset is ignored (manual 10.5.2)");
      }
      shift(ctx, so);
    } else if (r->parsed()) {
      name = "reverse";
      ReverseOptions ro;
      if (paste_after) ro.paste_after = paste_after;
      reverse(ctx, ro);
    } else if (b->parsed()) {
      name = "block-change";
      if (*o_vel_ptp) bo.vel_ptp = vel_ptp;
      if (*o_vel_cp) bo.vel_cp = vel_cp;
      if (*o_acc) bo.acc = acc;
      if (*o_apo) bo.apo_dist = apo;
      if (*o_tool) bo.tool_no = tool_no;
      if (*o_base) bo.base_no = base_no;
      if (cont) bo.cont = true;
      if (exact) bo.cont = false;
      block_change(ctx, bo);
    } else if (c->parsed()) {
      name = "clean";
      clean(ctx);
    } else if (a->parsed()) {
      name = "adjust";
      if (!tcp && !base_mode)
        throw EditError(Errc::BadOption, Where{"adjust"}, "give --tcp or --base-adjust");
      AdjustOptions ao;
      ao.tcp = tcp;
      if (!from.empty()) ao.from = parse_frame_option("--from", from);
      if (!to.empty()) ao.to = parse_frame_option("--to", to);
      if (*o_from_no) ao.from_no = from_no;
      if (*o_to_no) ao.to_no = to_no;
      adjust(ctx, ao);
    }
    const int files = finish(ctx, outs, std::cout);
    print_report(rep, common.quiet);
    std::cout << name << ": " << rep.changes() << " change(s)"
              << (common.opt.dry_run ? ", dry run" : "") << ", " << files << " file(s)"
              << (common.opt.dry_run ? " would be written" : " written") << "\n";
    return 0;
  } catch (const EditError& e) {
    std::cerr << e.what() << "\n";
    std::cerr << "nothing written\n";
    return 1;
  } catch (const std::exception& e) {
    // A defect of the tool (not of the input): say so; the files are not written.
    std::cerr << "krcell edit: internal error: " << e.what() << "\nnothing written\n";
    return 1;
  }
}

}  // namespace krcell::edit
