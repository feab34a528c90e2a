# Benchmarks: long-running measurements, separate from the test suite.
add_executable(accuracy_3d accuracy_3d.cpp)
target_link_libraries(accuracy_3d PRIVATE forsense3d forsense3d_synth CLI11::CLI11)
target_compile_options(accuracy_3d PRIVATE ${FORSENSE3D_WARNINGS})
