# Models of a radio or network link between a sensor (or ground station) and the vehicle.
add_library(flight_link src/link_model.cpp)
add_library(flight::link ALIAS flight_link)
target_include_directories(flight_link PUBLIC include)
target_link_libraries(flight_link PUBLIC yaml-cpp PRIVATE flight_warnings)
