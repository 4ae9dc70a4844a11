#!/usr/bin/env bash
# A reader no one here wrote: installs @mcap/core and @foxglove/omgidl-serialization into the build
# tree, flies a short lockstep mission with --record, exports CSV and lets the node script check
# the file and compare every decoded message with the export.
# usage: external_reader_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
node_dir="$build/tests/recorder/node"
work=$(mktemp -d /tmp/flight-recorder-external.XXXXXX)
trap 'rm -rf "$work"' EXIT
if [ ! -d "$node_dir/node_modules/@mcap/core" ] || [ ! -d "$node_dir/node_modules/@foxglove/omgidl-serialization" ]; then
  mkdir -p "$node_dir"
  # Pinned: the versions this check was written against.
  npm install --prefix "$node_dir" --no-audit --no-fund --silent \
    @mcap/core@2.2.2 @mcap/support@1.1.0 @foxglove/omgidl-serialization@1.0.3 @foxglove/omgidl-parser@1.1.0
fi
# Each chunk compression the recorder writes ("lz4" is the LZ4 frame format, which @mcap/support's
# wasm-lz4 decodes); the reader would refuse a chunk it cannot decompress.
for comp in zstd lz4; do
  out="$work/$comp"
  "$build/bin/flight-sitl" --lockstep -q --mission "$src/tests/recorder/short_mission.yaml" --record "$out.mcap" \
    --record-compression "$comp" --run-dir "$out-run" > "$out-sitl.log" || { cat "$out-sitl.log" "$out-run/flight-recorder.log"; exit 1; }
  "$build/bin/flight-recorder" info "$out.mcap" | head -1
  "$build/bin/flight-recorder" info "$out.mcap" | head -1 | grep -q "($comp)" || { echo "$comp: chunks not $comp"; exit 1; }
  "$build/bin/flight-recorder" export "$out.mcap" --csv "$out-csv"
  NODE_PATH="$node_dir/node_modules" node "$src/tests/recorder/mcap_external_check.cjs" "$out.mcap" "$out-csv" "$comp"
done
