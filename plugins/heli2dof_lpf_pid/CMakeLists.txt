# Seed 002's 2-DOF helicopter controller; it designs from the helicopter model (lib/model/heli2dof).
flight_add_plugin(heli2dof_lpf_pid heli2dof_lpf_pid.cpp)
target_link_libraries(flight_plugin_heli2dof_lpf_pid PRIVATE flight::model)
