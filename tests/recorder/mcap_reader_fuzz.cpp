// libFuzzer target for the MCAP reader: any byte string is refused with a message or read, never
// a crash, a hang or a sanitizer report. Built with clang by `ninja mcap_reader_fuzz` (not part
// of the default build); run: build/tests/recorder/mcap_reader_fuzzer -max_total_time=60 CORPUS_DIR
#include <cstddef>
#include <cstdint>
#include <vector>

#include "flight/rec/mcap_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  flight::rec::McapReader strict;
  (void)strict.parse(bytes);
  flight::rec::McapReader tolerant;
  (void)tolerant.parse(bytes, {.allow_truncated = true});
  return 0;
}
