#include "security.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string_view>

extern char** environ;

namespace krcell::dds {

namespace fs = std::filesystem;

namespace {

// Runs openssl with the arguments (no shell). Returns its output (stdout and stderr); throws
// with the output on failure.
std::string openssl(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string prog = "openssl";
  argv.push_back(prog.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  int out[2];
  if (pipe(out) != 0) throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawn_file_actions_adddup2(&fa, out[1], 2);
  posix_spawn_file_actions_addclose(&fa, out[0]);
  pid_t pid;
  const int rc = posix_spawnp(&pid, "openssl", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(out[1]);
  if (rc != 0) {
    close(out[0]);
    throw std::runtime_error("cannot run openssl: " + std::string(std::strerror(rc)) +
                             " (install the Debian package openssl)");
  }
  std::string text;
  char buf[4096];
  ssize_t n;
  while ((n = read(out[0], buf, sizeof buf)) > 0) text.append(buf, static_cast<std::size_t>(n));
  close(out[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd = "openssl";
    for (const auto& a : args) cmd += " " + a;
    throw std::runtime_error("failed: " + cmd + "\n" + text);
  }
  return text;
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

std::string domains_xml(const SecurityInitOptions& o, const char* indent) {
  std::ostringstream s;
  s << indent << "<domains><id_range><min>" << o.domain_min << "</min><max>" << o.domain_max
    << "</max></id_range></domains>\n";
  return s.str();
}

std::string governance(const SecurityInitOptions& o) {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- krcell DDS Security governance, written by `krcell security init`. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
)" + domains_xml(o, "      ") +
         R"(      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

enum class Role { Cell, Operator, Monitor };

std::string permissions(const SecurityInitOptions& o, const std::string& id,
                        const std::string& subject, Role role) {
  std::ostringstream s;
  s << R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- krcell DDS Security permissions for ")"
    << id << R"(", written by `krcell security init`. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="krcell_)"
    << id << R"(">
      <subject_name>)"
    << subject << R"(</subject_name>
      <validity>
        <not_before>2020-01-01T00:00:00</not_before>
        <not_after>2099-12-31T23:59:59</not_after>
      </validity>
      <allow_rule>
)" << domains_xml(o, "        ");
  switch (role) {
    case Role::Cell:  // the cell writes state and replies and reads requests
      s << "        <publish><topics><topic>*</topic></topics></publish>\n"
           "        <subscribe><topics><topic>*</topic></topics></subscribe>\n";
      break;
    case Role::Operator:  // reads everything, writes command requests only
      s << "        <publish><topics><topic>krcell/*/*/command/request</topic></topics></publish>\n"
           "        <subscribe><topics><topic>*</topic></topics></subscribe>\n";
      break;
    case Role::Monitor:  // reads only
      s << "        <subscribe><topics><topic>*</topic></topics></subscribe>\n";
      break;
  }
  s << R"(      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return s.str();
}

bool valid_identity(const std::string& id) {
  if (id.empty() || id.size() > 48) return false;
  for (char ch : id)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-') return false;
  return true;
}

}  // namespace

int security_init(const SecurityInitOptions& o) {
  try {
    const fs::path dir(o.dir);
    fs::create_directories(dir);
    if (!o.force && fs::exists(dir / "ca_cert.pem")) {
      std::cerr << "krcell security: " << (dir / "ca_cert.pem").string()
                << " exists (use --force to overwrite)\n";
      return 1;
    }
    const std::string days = std::to_string(o.days);
    const auto p = [&](const std::string& name) { return (dir / name).string(); };
    openssl({"req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
             "-sha256", "-days", days, "-subj", "/C=DE/O=krcell/CN=krcell CA", "-keyout",
             p("ca_key.pem"), "-out", p("ca_cert.pem")});
    fs::permissions(p("ca_key.pem"), fs::perms::owner_read | fs::perms::owner_write);
    write_file(dir / "governance.xml", governance(o));
    openssl({"smime", "-sign", "-text", "-in", p("governance.xml"), "-out", p("governance.p7s"),
             "-signer", p("ca_cert.pem"), "-inkey", p("ca_key.pem")});
    std::vector<std::pair<std::string, Role>> ids = {
        {"cell", Role::Cell}, {"operator", Role::Operator}, {"monitor", Role::Monitor}};
    for (const auto& n : o.extra_operators) ids.emplace_back(n, Role::Operator);
    for (const auto& n : o.extra_monitors) ids.emplace_back(n, Role::Monitor);
    for (const auto& [id, role] : ids) {
      if (!valid_identity(id)) throw std::runtime_error("bad identity name '" + id + "'");
      const std::string key = p(id + "_key.pem"), csr = p(id + ".csr"), cert = p(id + "_cert.pem");
      openssl({"req", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
               "-sha256", "-subj", "/C=DE/O=krcell/CN=" + id, "-keyout", key, "-out", csr});
      fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write);
      openssl({"x509", "-req", "-in", csr, "-CA", p("ca_cert.pem"), "-CAkey", p("ca_key.pem"),
               "-CAcreateserial", "-sha256", "-days", days, "-out", cert});
      fs::remove(csr);
      const std::string out =
          openssl({"x509", "-in", cert, "-noout", "-subject", "-nameopt", "RFC2253"});
      const auto at = out.find("subject=");
      if (at == std::string::npos) throw std::runtime_error("no subject in: " + out);
      std::string subject = out.substr(at + 8, out.find('\n', at) - at - 8);
      while (!subject.empty() && (subject.back() == '\n' || subject.back() == ' '))
        subject.pop_back();
      const std::string xml = p("permissions_" + id + ".xml");
      write_file(xml, permissions(o, id, subject, role));
      openssl({"smime", "-sign", "-text", "-in", xml, "-out", p("permissions_" + id + ".p7s"),
               "-signer", p("ca_cert.pem"), "-inkey", p("ca_key.pem")});
    }
    std::cout << "DDS Security files written to " << dir.string()
              << "\n  CA: ca_cert.pem (keep ca_key.pem offline)\n  identities:";
    for (const auto& [id, role] : ids) std::cout << " " << id;
    std::cout << "\n  use: security.dir: " << dir.string() << " and security.identity: <id>\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "krcell security: " << e.what() << "\n";
    return 1;
  }
}

int security_main(int argc, char** argv) {
  const char* usage =
      "usage: krcell security init DIR [--days N] [--domains MIN:MAX] [--operator NAME]...\n"
      "                                [--monitor NAME]... [--force]\n"
      "Creates a CA, identities (cell, operator, monitor, and any named) and the signed DDS\n"
      "Security governance and permissions: operators may write commands, monitors only read.\n";
  if (argc < 3 || std::string_view(argv[1]) != "init") {
    std::cerr << usage;
    return 2;
  }
  SecurityInitOptions o;
  o.dir = argv[2];
  for (int i = 3; i < argc; ++i) {
    const std::string_view a = argv[i];
    const bool has_value = i + 1 < argc;
    try {
      if (a == "--force")
        o.force = true;
      else if (a == "--days" && has_value)
        o.days = std::stoi(argv[++i]);
      else if (a == "--operator" && has_value)
        o.extra_operators.emplace_back(argv[++i]);
      else if (a == "--monitor" && has_value)
        o.extra_monitors.emplace_back(argv[++i]);
      else if (a == "--domains" && has_value) {
        const std::string v = argv[++i];
        const auto colon = v.find(':');
        if (colon == std::string::npos) throw std::invalid_argument(v);
        o.domain_min = std::stoi(v.substr(0, colon));
        o.domain_max = std::stoi(v.substr(colon + 1));
      } else {
        std::cerr << "krcell security: unknown argument '" << a << "'\n" << usage;
        return 2;
      }
    } catch (const std::logic_error&) {
      std::cerr << "krcell security: bad value for " << a << "\n" << usage;
      return 2;
    }
  }
  if (o.days < 1 || o.domain_min < 0 || o.domain_max > 232 || o.domain_min > o.domain_max) {
    std::cerr << "krcell security: --days must be >= 1 and --domains within 0:232\n";
    return 2;
  }
  return security_init(o);
}

}  // namespace krcell::dds
