flight_add_plugin(pid_cascade pid_cascade.cpp)
