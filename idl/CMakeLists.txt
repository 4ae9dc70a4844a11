include(${PROJECT_SOURCE_DIR}/cmake/FlightIdl.cmake)
flight_generate_idl(TARGET flight_idl IDL
  ImuSample.idl MocapPose.idl StateEstimate.idl Setpoint.idl ActuatorCommand.idl
  MotorFeedback.idl PlantTruth.idl ControllerStatus.idl ControlRequest.idl ControlReply.idl GroundSetpoint.idl)
add_library(flight::idl ALIAS flight_idl)
install(TARGETS flight_idl LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
