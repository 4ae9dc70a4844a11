// throws.so: a C++ plugin written with the helper whose constructor throws. The export macro must
// turn the exception into create()'s error text; nothing may cross the C ABI.
#include <stdexcept>

#include "flight/plugin.hpp"

namespace {

class Throws final : public flight::plugin::Controller {
 public:
  explicit Throws(const flight::plugin::Design& d) {
    (void)d;
    throw std::invalid_argument("bad params");
  }
  int32_t step(const flight_plugin_input& in, flight_plugin_output& out) noexcept override {
    (void)in;
    out.count = 0;
    return FLIGHT_PLUGIN_ERROR;
  }
};

}  // namespace

FLIGHT_PLUGIN_EXPORT(Throws, "throws", "0.0.1", "test plugin: the constructor throws", FLIGHT_OUTPUT_THRUST_TORQUE);
