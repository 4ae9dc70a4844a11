# flight-fit: locates where a recording and the nominal model differ, names the missing physics
# from a catalogue, fits it with Ceres and writes it back into the model file.
find_package(Ceres REQUIRED)

# Everything but main, so that the tests drive the same code.
add_library(flight_modelfit_core STATIC
  flight_log.cpp replay.cpp catalogue.cpp effect_fit.cpp mismatch.cpp diagnose.cpp tf_fit.cpp
  mcap_source.cpp time_join.cpp imu_channels.cpp csv_source.cpp rotor_spikes.cpp source_report.cpp summary_json.cpp
  summary_text.cpp report.cpp)
target_include_directories(flight_modelfit_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_modelfit_core
  PUBLIC flight::model nlohmann_json::nlohmann_json
  PRIVATE Ceres::ceres yaml-cpp flight::rec flight::dds flight::idl flight_warnings)

add_executable(flight-fit flight_fit_main.cpp)
target_link_libraries(flight-fit PRIVATE flight_modelfit_core CLI11::CLI11 flight_warnings)
install(TARGETS flight-fit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
