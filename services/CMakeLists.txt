add_subdirectory(sim)
add_subdirectory(mocap)
add_subdirectory(estimator)
add_subdirectory(sitl)
