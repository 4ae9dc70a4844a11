# Small SVG drawing helpers shared by the plots of flight-sitl and flight-design.
add_library(flight_plot src/svg.cpp)
add_library(flight::plot ALIAS flight_plot)
target_include_directories(flight_plot PUBLIC include)
target_link_libraries(flight_plot PRIVATE flight_warnings)
