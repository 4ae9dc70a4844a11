# cmake -DOUT=file.cpp -DIDL_FILES="a.idl;b.idl" -P embed_idl.cmake
# Writes a C++ file holding each IDL file's text, so that the recorder stores the exact schema
# it was built with in every recording (MCAP schema encoding "omgidl").
set(body "// Generated from idl/*.idl by embed_idl.cmake; do not edit.\n#include \"idl_texts.hpp\"\n\nnamespace flight::recorder {\n\nconst std::map<std::string, std::string>& idl_texts() {\n  static const std::map<std::string, std::string> texts = {\n")
foreach(f IN LISTS IDL_FILES)
  get_filename_component(name "${f}" NAME_WE)
  file(READ "${f}" text)
  string(APPEND body "    {\"${name}\", R\"flightidl(${text})flightidl\"},\n")
endforeach()
string(APPEND body "  };\n  return texts;\n}\n\n}  // namespace flight::recorder\n")
file(WRITE "${OUT}.tmp" "${body}")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
