# flight_add_subdirectories_if_present(dir...): adds each folder that has a CMakeLists.txt, so that
# a module being built up (a new plugin, service or test folder) joins the build when it lands
# without every author editing the same list.
function(flight_add_subdirectories_if_present)
  foreach(dir IN LISTS ARGN)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
      add_subdirectory(${dir})
    endif()
  endforeach()
endfunction()
