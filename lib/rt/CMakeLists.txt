add_library(flight_rt src/rt_thread.cpp)
add_library(flight::rt ALIAS flight_rt)
target_include_directories(flight_rt PUBLIC include)
target_link_libraries(flight_rt PUBLIC Threads::Threads PRIVATE flight_warnings)
