# cmake -DIN=params.yaml -DOUT=schema.c -P EmbedParamsSchema.cmake
# Writes a C file whose flight_plugin_params_schema() returns IN's text (plugin_api.h). Bytes, not
# a string literal: the YAML may hold any quote or backslash, and C has no raw strings.
file(READ "${IN}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REPEAT "0x..," 16 line)  # CMake's regex has no {16}
string(REGEX REPLACE "(${line})" "\\1\n  " bytes "${bytes}")
file(WRITE "${OUT}" "/* Generated from ${IN} by cmake/EmbedParamsSchema.cmake. */
#include \"flight/plugin_api.h\"

static const char schema[] = {
  ${bytes}0x00};

__attribute__((visibility(\"default\"))) const char* flight_plugin_params_schema(void) { return schema; }
")
