flight_add_plugin(lqr lqr.cpp)
# The allocation matrix of the model file maps the paper's inputs (squared rotor speeds) to thrust
# and torques.
target_link_libraries(flight_plugin_lqr PRIVATE flight::model)
