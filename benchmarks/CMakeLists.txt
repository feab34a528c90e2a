# Benchmarks: long-running measurements, separate from the test suite.
add_executable(accuracy_3d accuracy_3d.cpp)
target_link_libraries(accuracy_3d PRIVATE forsense3d forsense3d_synth CLI11::CLI11)
target_compile_options(accuracy_3d PRIVATE ${FORSENSE3D_WARNINGS})
add_executable(speed_3d speed_3d.cpp)
target_link_libraries(speed_3d PRIVATE forsense3d forsense3d_synth CLI11::CLI11 ${PCL_LIBRARIES})
target_include_directories(speed_3d SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(speed_3d PRIVATE ${PCL_DEFINITIONS})
