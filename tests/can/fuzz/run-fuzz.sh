#!/usr/bin/env bash
# Builds the CAN frame fuzz target with clang (libFuzzer, AddressSanitizer, UBSan) from the
# library's codec sources alone, and runs it for a bounded time: any crash, sanitizer report,
# timeout (5 s on one input) or memory above 512 MB fails. A seed corpus of real transfers
# (encoded by the library) starts it in the interesting part of the input space.
# Usage: run-fuzz.sh BUILD_DIR [SECONDS]. Exit 77 when clang's libFuzzer is not installed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../../.." && pwd)
build=$(cd "$1" && pwd)
seconds=${2:-60}
cxx=$(command -v clang++ || command -v clang++-14 || true)
[ -n "$cxx" ] || { echo "run-fuzz: clang++ missing (deploy/install-deps.sh)"; exit 77; }
out="$build/can-fuzz"
mkdir -p "$out/corpus"
lib="$src/lib/can/src"
"$cxx" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I "$src/lib/can/include" "$here/frame_fuzz.cpp" \
  "$lib/bit_codec.cpp" "$lib/crc16.cpp" "$lib/messages.cpp" "$lib/transfer.cpp" \
  -o "$out/frame_fuzz" || { echo "run-fuzz: cannot build with $cxx (libclang-rt-14-dev installs libFuzzer)"; exit 77; }
# Seeds: a RawCommand frame, an ESC Status (three frames) and a NodeStatus, in the input format.
printf '\x64\x06\x04\x08\x48\x01\xff\x7f\xff\xf0\x00\x00\x00\xc0' > "$out/corpus/raw"
printf '\x14\x0a\x04\x10\x68\x01\x12\x34\x00\x00\x00\x00\x00\x83\x14\x0a\x04\x10\x68\x01\x00\x00\x00\x00\x00\x00\x00\x23\x14\x0a\x04\x10\x63\x01\x00\x00\x43' > "$out/corpus/status"
printf '\x14\x55\x01\x18\x48\x01\x00\x00\x00\x00\x00\x00\x00\xc0' > "$out/corpus/node"
echo "run-fuzz: ${seconds} s of libFuzzer on the frame decoder and reassembler"
"$out/frame_fuzz" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=512 -max_len=512 -print_final_stats=1 \
  "$out/corpus" 2>&1 | tail -25
