add_library(flight_mission src/mission.cpp src/attitude_steps.cpp)
add_library(flight::mission ALIAS flight_mission)
target_include_directories(flight_mission PUBLIC include)
target_link_libraries(flight_mission PRIVATE yaml-cpp flight_warnings)
