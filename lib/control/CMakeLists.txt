add_library(flight_control src/ziegler_nichols.cpp src/lti.cpp src/dare.cpp src/place.cpp src/step_metrics.cpp
  src/hover_model.cpp src/hover_lqr.cpp src/attitude_observer_design.cpp src/lpf_pid.cpp src/position_cascade.cpp
  src/heli2dof_lpf_pid.cpp src/siso_loop.cpp src/identified_speed_loop.cpp src/delay_loop.cpp src/mjls.cpp)
add_library(flight::control ALIAS flight_control)
target_include_directories(flight_control PUBLIC include)
target_link_libraries(flight_control PUBLIC Eigen3::Eigen PRIVATE flight_warnings)
