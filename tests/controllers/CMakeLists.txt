# The controller plugins of seeds 001 and 004 and the design routines behind them.
flight_add_test(control_design_test LABEL unit SOURCES design_test.cpp LIBS flight::control)
