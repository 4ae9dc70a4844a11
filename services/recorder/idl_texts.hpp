#pragma once
// The text of every idl/*.idl file, by type name ("ImuSample"), embedded at build time.
#include <map>
#include <string>

namespace flight::recorder {
const std::map<std::string, std::string>& idl_texts();
}
