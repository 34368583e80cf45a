// `krcell security init DIR`: a CA, identities and signed governance/permissions for DDS Security.
#pragma once

#include <string>
#include <vector>

namespace krcell::dds {

struct SecurityInitOptions {
  std::string dir;
  int days = 3650;     // certificate validity
  int domain_min = 0;  // domains the governance and permissions cover
  int domain_max = 232;
  bool force = false;                        // overwrite an existing directory's files
  std::vector<std::string> extra_operators;  // further operator identities
  std::vector<std::string> extra_monitors;   // further monitor identities
};

// Creates DIR with ca_cert.pem/ca_key.pem, <id>_cert.pem/<id>_key.pem for cell, operator and
// monitor, governance.xml/.p7s and permissions_<id>.xml/.p7s (signed by the CA with the openssl
// CLI). Cells may publish and subscribe everything; operators may write command requests and
// read everything; monitors may only read. Returns 0 on success; prints errors to stderr.
int security_init(const SecurityInitOptions& o);

// CLI entry: `krcell security init DIR [--days N] [--domains MIN:MAX] [--operator NAME]...
// [--monitor NAME]... [--force]`. argv[0] is "security".
int security_main(int argc, char** argv);

}  // namespace krcell::dds
