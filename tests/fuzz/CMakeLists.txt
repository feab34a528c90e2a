# libFuzzer targets, one per reader (scripts/fuzz.sh builds, seeds and runs them). Configured
# only with -DFORSENSE3D_FUZZ=ON under clang, which builds everything with
# -fsanitize=fuzzer-no-link,address,undefined (the top-level CMakeLists.txt).
add_custom_target(forsense3d_fuzzers)

# What the fixtures write with directly (fuzz_fixtures.hpp): OpenCV's PNG encoder, SQLite and
# the compressors.
set(FORSENSE3D_FUZZ_LIBS opencv_core opencv_imgcodecs ${FORSENSE3D_LIB_sqlite3}
    ${FORSENSE3D_LIB_lz4} ${FORSENSE3D_LIB_zstd} ${FORSENSE3D_LIB_bz2} ${FORSENSE3D_LIB_z})

# fuzz_NAME from fuzz_NAME.cpp: libFuzzer's main, the library (and ARGN), and the library's
# private headers (io/decompress.hpp, the recording readers' inner parsers).
function(forsense3d_fuzzer name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE forsense3d ${FORSENSE3D_FUZZ_LIBS} ${ARGN})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/libforsense3d/io/src)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined
                         ${FORSENSE3D_WARNINGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(forsense3d_fuzzers fuzz_${name})
endfunction()

foreach(name
    capture_json frames_csv truth_json depth_png rgb_image
    ros1_bag mcap recording rosbag2_metadata rosbag2_db3 ros_messages decompress
    stray tum scanner3d
    las pcd ply xyz
    log_products tags gps results_csv results_json results_db chord_lut)
  forsense3d_fuzzer(${name})
endforeach()
forsense3d_fuzzer(scene_json forsense3d_synth)
forsense3d_fuzzer(qsm_reference forsense3d_synth)

# The seed inputs the project's own writers make (scripts/fuzz.sh adds the command line's and
# real recordings).
add_executable(forsense3d_fuzz_seeds make_seeds.cpp)
target_link_libraries(forsense3d_fuzz_seeds PRIVATE forsense3d forsense3d_synth
                      ${FORSENSE3D_FUZZ_LIBS})
target_include_directories(forsense3d_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/libforsense3d/io/src)
target_compile_options(forsense3d_fuzz_seeds PRIVATE ${FORSENSE3D_WARNINGS})
add_dependencies(forsense3d_fuzzers forsense3d_fuzz_seeds)
