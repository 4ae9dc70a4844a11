cmake_minimum_required(VERSION 3.22)
project(flightd VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the RT loop and the lockstep benchmark should not be measured unoptimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FLIGHT_BUILD_TESTS "Build the test suite" ON)
option(FLIGHT_BUILD_BENCHMARKS "Build the benchmarks" ON)

# Warnings for our own code only; generated IDL code gets none (see cmake/FlightIdl.cmake).
add_library(flight_warnings INTERFACE)
target_compile_options(flight_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

include(GNUInstallDirs)
include(cmake/FlightOptionalDirs.cmake)
# Plugins live in one root-owned directory; flightd refuses files outside it (see daemon/plugin_loader.cpp).
set(FLIGHT_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/flight/plugins")
# During development every binary and plugin lands in build/bin and build/plugins.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(FLIGHT_PLUGIN_BUILD_DIR "${CMAKE_BINARY_DIR}/plugins")

add_subdirectory(idl)
add_subdirectory(lib)
add_subdirectory(plugins)
add_subdirectory(daemon)
add_subdirectory(services)
# Deployment: systemd units, /etc/flight and the Debian package.
flight_add_subdirectories_if_present(systemd deploy)

if(FLIGHT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLIGHT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
