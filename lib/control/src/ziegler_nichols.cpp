#include "flight/control/ziegler_nichols.hpp"

namespace flight::control {

ZnGains ziegler_nichols(double kcr, double tcr, ZnType type) {
  switch (type) {
    case ZnType::p: return {0.5 * kcr, 0.0, 0.0};
    case ZnType::pi: return {0.45 * kcr, tcr / 1.2, 0.0};
    case ZnType::pid: break;
  }
  return {0.6 * kcr, tcr / 2.0, tcr / 8.0};
}

bool parse_zn_type(const std::string& s, ZnType& out) {
  if (s == "p") out = ZnType::p;
  else if (s == "pi") out = ZnType::pi;
  else if (s == "pid") out = ZnType::pid;
  else return false;
  return true;
}

}  // namespace flight::control
