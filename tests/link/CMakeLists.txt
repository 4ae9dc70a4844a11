flight_add_test(link_model_test LABEL unit SOURCES link_model_test.cpp LIBS flight::link yaml-cpp)
flight_add_test(loss_flight_test LABEL integration SOURCES loss_flight_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 600)
add_dependencies(loss_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_lqr)
