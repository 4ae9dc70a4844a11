#include "flight/dds/security.hpp"

#include <unistd.h>

#include <cstdlib>

namespace flight::dds {

namespace {
bool readable(const std::string& path) { return access(path.c_str(), R_OK) == 0; }
}  // namespace

bool security_settings(const std::string& participant_name, SecuritySettings& out, std::string& err) {
  out = {};
  const char* dir_env = std::getenv("FLIGHT_DDS_SECURITY");
  if (!dir_env || !*dir_env) return true;
  const std::string dir = dir_env;
  const char* id_env = std::getenv("FLIGHT_DDS_IDENTITY");
  out.enabled = true;
  out.identity = id_env && *id_env ? id_env : participant_name;
  const std::string ca = dir + "/ca.pem", governance = dir + "/governance.p7s";
  const std::string own = dir + "/" + out.identity;
  const std::string cert = own + "/cert.pem", key = own + "/key.pem", permissions = own + "/permissions.p7s";
  for (const std::string* f : {&ca, &governance, &cert, &key, &permissions}) {
    if (!readable(*f)) {
      err = "DDS-Security is on (FLIGHT_DDS_SECURITY=" + dir + ") but " + *f + " is missing or unreadable for identity '" +
            out.identity + "' (deploy/security/make-keys.sh makes one per process)";
      return false;
    }
  }
  // Fast DDS 2.9 takes "file://" followed by the path (an absolute path gives three slashes).
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.", acc = "dds.sec.access.builtin.Access-Permissions.";
  out.properties = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {pki + "identity_ca", "file://" + ca},
      {pki + "identity_certificate", "file://" + cert},
      {pki + "private_key", "file://" + key},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {acc + "permissions_ca", "file://" + ca},
      {acc + "governance", "file://" + governance},
      {acc + "permissions", "file://" + permissions},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  return true;
}

}  // namespace flight::dds
