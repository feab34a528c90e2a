find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file, so that ctest runs them in parallel and names them by file.
function(forsense3d_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE forsense3d forsense3d_synth GTest::gtest GTest::gtest_main
                        ${ARGN})
  target_compile_definitions(${name} PRIVATE
    FORSENSE3D_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FORSENSE3D_CLI="$<TARGET_FILE:forsense3d_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

forsense3d_test(camera_test core/camera_test.cpp)
forsense3d_test(random_test core/random_test.cpp)
forsense3d_test(atomic_write_test io/atomic_write_test.cpp)
forsense3d_test(capture_test io/capture_test.cpp opencv_core opencv_imgcodecs)
forsense3d_test(truth_test io/truth_test.cpp)
forsense3d_test(lifting_test lifting/lifting_test.cpp)
forsense3d_test(scene_test synth/scene_test.cpp)
forsense3d_test(sensors_test synth/sensors_test.cpp)
forsense3d_test(stem_test synth/stem_test.cpp)
forsense3d_test(raycast_test synth/raycast_test.cpp)
forsense3d_test(noise_test synth/noise_test.cpp)
forsense3d_test(generate_test synth/generate_test.cpp)
forsense3d_test(presets_test synth/presets_test.cpp)
forsense3d_test(cli_test tools/cli_test.cpp opencv_core opencv_imgcodecs)
add_dependencies(cli_test forsense3d_cli)
forsense3d_test(chord_test measure/chord_test.cpp)
forsense3d_test(frame_test measure/frame_test.cpp)
