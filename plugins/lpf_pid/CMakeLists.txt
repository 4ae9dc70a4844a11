flight_add_plugin(lpf_pid lpf_pid.cpp)
