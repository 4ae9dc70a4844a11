add_library(flight_dds src/participant.cpp src/qos.cpp src/domain_lease.cpp src/security.cpp src/stop_signals.cpp)
add_library(flight::dds ALIAS flight_dds)
target_include_directories(flight_dds PUBLIC include)
target_link_libraries(flight_dds PUBLIC fastrtps fastcdr PRIVATE flight::rt flight_warnings)
