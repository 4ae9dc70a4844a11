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
  LIBS flight_modelfit_core flight::model)
