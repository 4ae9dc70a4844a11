add_library(flight_model src/vehicle_model.cpp src/mixer.cpp src/rigid_body.cpp src/heli2dof.cpp)
add_library(flight::model ALIAS flight_model)
target_include_directories(flight_model PUBLIC include)
target_link_libraries(flight_model PUBLIC Eigen3::Eigen PRIVATE yaml-cpp flight_warnings)
