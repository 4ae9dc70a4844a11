# MCAP writer and reader (flight::rec). Written here rather than taken from the mcap C++ library
# because Debian 12 does not package it; the format is small and the spec is exact.
find_package(ZLIB REQUIRED)
find_library(FLIGHT_ZSTD_LIBRARY zstd REQUIRED)
find_path(FLIGHT_ZSTD_INCLUDE zstd.h REQUIRED)
find_library(FLIGHT_LZ4_LIBRARY lz4 REQUIRED)
find_path(FLIGHT_LZ4_INCLUDE lz4frame.h REQUIRED)

add_library(flight_rec src/mcap_writer.cpp src/mcap_reader.cpp src/mcap_format.cpp)
add_library(flight::rec ALIAS flight_rec)
target_include_directories(flight_rec PUBLIC include PRIVATE ${FLIGHT_ZSTD_INCLUDE} ${FLIGHT_LZ4_INCLUDE})
target_link_libraries(flight_rec PRIVATE ZLIB::ZLIB ${FLIGHT_ZSTD_LIBRARY} ${FLIGHT_LZ4_LIBRARY} flight_warnings)
