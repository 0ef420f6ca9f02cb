# PNG figures for the command-line tools, drawn by gnuplot (Debian's gnuplot-nox): the tool
# writes the data and a script, gnuplot renders. Tools only: the libraries never plot.
add_library(digitus_plot src/plot.cpp)
add_library(digitus::plot ALIAS digitus_plot)
target_include_directories(digitus_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(digitus_plot PUBLIC digitus::common PRIVATE digitus::warnings)
