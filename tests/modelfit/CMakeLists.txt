# flight-fit: synthetic closed-loop flights with a known effect in the truth plant (and none), the
# first-order-plus-dead-time fit, and the MCAP reader path.
flight_add_test(modelfit_diagnose_test LABEL unit TIMEOUT 900
  SOURCES diagnose_test.cpp
  LIBS flight_modelfit_core flight::model)

flight_add_test(modelfit_tf_test LABEL unit
  SOURCES tf_fit_test.cpp
  LIBS flight_modelfit_core)

flight_add_test(modelfit_mcap_test LABEL unit TIMEOUT 300
  SOURCES mcap_source_test.cpp
  LIBS flight_modelfit_core flight::model flight::rec flight::dds flight::idl)

flight_add_test(modelfit_cli_test LABEL integration TIMEOUT 300
  SOURCES flight_fit_cli_test.cpp
  LIBS flight_modelfit_core flight::model flight::rec flight::dds flight::idl)
target_compile_definitions(modelfit_cli_test PRIVATE FLIGHT_FIT="$<TARGET_FILE:flight-fit>")
add_dependencies(modelfit_cli_test flight-fit)

# Whole stack in lockstep (several processes): serial, like the other flights.
flight_add_test(modelfit_sitl_test LABEL integration TIMEOUT 900 RUN_SERIAL
  SOURCES sitl_fit_test.cpp
  LIBS flight_modelfit_core flight::model)
add_dependencies(modelfit_sitl_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight-recorder
  flight_plugin_pid_cascade)

# Not a test: the length benchmark (tests/modelfit/bench_modelfit.sh prints its table).
add_executable(modelfit_bench diagnose_bench.cpp)
target_link_libraries(modelfit_bench PRIVATE flight_modelfit_core flight::model flight_warnings)

flight_add_test(modelfit_several_flights_test LABEL unit TIMEOUT 600
  SOURCES several_flights_test.cpp
  LIBS flight_modelfit_core flight::model)

flight_add_test(modelfit_csv_test LABEL unit
  SOURCES csv_source_test.cpp
  LIBS flight_modelfit_core flight::model)

flight_add_test(modelfit_imu_test LABEL unit TIMEOUT 600
  SOURCES imu_channels_test.cpp
  LIBS flight_modelfit_core flight::model)
