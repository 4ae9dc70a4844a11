#pragma once
// DDS-Security as a deployment option. FLIGHT_DDS_SECURITY=DIR (a directory made by
// deploy/security/make-keys.sh) turns on Fast DDS's builtin plugins for every participant of the
// process: PKI-DH authentication against DIR/ca.pem, Access-Permissions with DIR/governance.p7s
// and the identity's own signed permissions, AES-GCM-GMAC for the protection the governance asks.
// The identity is FLIGHT_DDS_IDENTITY if set, else the participant's name ("flightd", ...), and its
// files are DIR/IDENTITY/{cert.pem,key.pem,permissions.p7s}.
//
// Security asked for but not possible is an error, never a quiet fall-back to an open participant:
// a vehicle that was meant to refuse strangers must not start accepting them because a file moved.
#include <string>
#include <utility>
#include <vector>

namespace flight::dds {

struct SecuritySettings {
  bool enabled = false;
  std::string identity;
  std::vector<std::pair<std::string, std::string>> properties;  // Fast DDS property name, value
};

// Reads the environment. Returns false with err filled when security is asked for but a file is
// missing or unreadable.
bool security_settings(const std::string& participant_name, SecuritySettings& out, std::string& err);

}  // namespace flight::dds
