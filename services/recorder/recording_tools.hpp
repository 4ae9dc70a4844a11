#pragma once
// The offline subcommands of flight-recorder: info, export --csv, recover. Each returns an empty
// string on success, else the reason.
#include <cstdint>
#include <string>

namespace flight::recorder {

struct RecoverReport {
  uint64_t chunks = 0, messages = 0;
  // Damaged chunks (or stretches) skipped, and the messages their MessageIndex records counted;
  // lost_unknown: stretches of which no index survived, so that their messages are not counted.
  uint64_t lost_chunks = 0, lost_messages = 0, lost_unknown = 0;
  std::string warning;  // where the damaged file stopped being readable
};

std::string info(const std::string& path, std::string& report);
std::string export_csv(const std::string& path, const std::string& dir, std::string& report);
std::string recover(const std::string& in, const std::string& out, RecoverReport& report);

}  // namespace flight::recorder
