find_package(GTest REQUIRED)
include(GoogleTest)

# The test files are gathered into a few executables by what they link beyond the library, so
# that the build links a few test programs and not one per file, and each test (ctest runs its
# executable once per test) starts without libraries it does not use:
#   forsense3d_tests        most files
#   forsense3d_image_tests  the files that also use OpenCV's image codecs (about 120 libraries)
#   forsense3d_viz_tests    the pictures' files (VTK)
# and, on their own, the two that use PCL's io library or Debian's ROS libraries.
# forsense3d_test(SOURCE [LIBS...]): the file joins the executable its libraries choose.
function(forsense3d_test source)
  set(group forsense3d_tests)
  if("opencv_imgcodecs" IN_LIST ARGN)
    set(group forsense3d_image_tests)
  endif()
  if("forsense3d_viz" IN_LIST ARGN)
    set(group forsense3d_viz_tests)
  endif()
  set_property(GLOBAL APPEND PROPERTY ${group}_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  set_property(GLOBAL APPEND PROPERTY ${group}_LIBS ${ARGN})
  set_property(GLOBAL APPEND PROPERTY FORSENSE3D_TEST_GROUPS ${group})
endfunction()

# A test executable: the library, GoogleTest, the source and command-line paths.
function(forsense3d_test_executable name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE forsense3d forsense3d_synth GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FORSENSE3D_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FORSENSE3D_CLI="$<TARGET_FILE:forsense3d_cli>")
  # The private headers some files test (io/src: time_series, decompress, image_codec;
  # measure/src: node_normals).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/libforsense3d/io/src
                                             ${PROJECT_SOURCE_DIR}/libforsense3d/measure/src)
  add_dependencies(${name} forsense3d_cli)  # the command-line tests run it
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  forsense3d_use_pch(${name} FROM forsense3d_cli)
endfunction()

forsense3d_test(core/allocator_test.cpp)
forsense3d_test(core/azimuth_test.cpp)
forsense3d_test(core/camera_test.cpp)
forsense3d_test(core/colour_registration_test.cpp)
forsense3d_test(core/random_test.cpp)
forsense3d_test(core/robust_stats_test.cpp)
forsense3d_test(core/version_test.cpp)
forsense3d_test(core/module_test.cpp)
forsense3d_test(core/pixel_mask_test.cpp)
forsense3d_test(core/plane_test.cpp)
forsense3d_test(core/simd_test.cpp)
forsense3d_test(core/tree_id_test.cpp)
forsense3d_test(core/enum_names_test.cpp)
forsense3d_test(io/atomic_write_test.cpp)
forsense3d_test(io/text_test.cpp)
# The private io/time_series.hpp.
forsense3d_test(io/time_series_test.cpp)
forsense3d_test(io/capture_test.cpp opencv_core opencv_imgcodecs)
forsense3d_test(io/capture_folder_test.cpp opencv_core opencv_imgcodecs)
forsense3d_test(io/capture_writer_test.cpp opencv_core opencv_imgcodecs)
forsense3d_test(io/convert_test.cpp)
forsense3d_test(io/truth_test.cpp)
forsense3d_test(io/ros_messages_test.cpp)
forsense3d_test(io/ros_message_encoders_test.cpp)
forsense3d_test(io/ros1_bag_test.cpp)
# The private io/decompress.hpp, checked against the compressors' own writers.
forsense3d_test(io/decompress_test.cpp ${FORSENSE3D_RECORDING_LIBS})
forsense3d_test(io/mcap_test.cpp)
# The private io/image_codec.hpp, cross-checked with OpenCV's imgcodecs.
forsense3d_test(io/image_codec_test.cpp opencv_core opencv_imgcodecs)
forsense3d_test(io/recording_test.cpp opencv_core opencv_imgcodecs)
forsense3d_test(io/stray_writer_test.cpp)
forsense3d_test(io/tum_writer_test.cpp)
forsense3d_test(io/scanner3d_writer_test.cpp)
# It cross-checks the reader with Debian's rosbag reader.
forsense3d_test_executable(ros1_bag_writer_test io/ros1_bag_writer_test.cpp)
target_include_directories(ros1_bag_writer_test SYSTEM PRIVATE ${FORSENSE3D_ROS_INCLUDE_DIRS})
target_link_libraries(ros1_bag_writer_test PRIVATE ${FORSENSE3D_ROS_LIBS})
forsense3d_test(lifting/lifting_test.cpp)
forsense3d_test(synth/scene_test.cpp)
forsense3d_test(synth/sensors_test.cpp)
forsense3d_test(synth/stem_test.cpp)
forsense3d_test(synth/raycast_test.cpp)
forsense3d_test(synth/noise_test.cpp)
forsense3d_test(synth/generate_test.cpp)
forsense3d_test(synth/presets_test.cpp)
forsense3d_test(tools/cli_test.cpp opencv_core opencv_imgcodecs)
forsense3d_test(tools/convert_test.cpp)
forsense3d_test(tools/db_command_test.cpp)
forsense3d_test(measure/chord_test.cpp)
forsense3d_test(measure/frame_test.cpp)
forsense3d_test(measure/node_normals_test.cpp)
forsense3d_test(measure/normals_test.cpp)
forsense3d_test(measure/ground_plane_test.cpp)
forsense3d_test(measure/gravity_test.cpp)
forsense3d_test(measure/scene_gravity_test.cpp)
forsense3d_test(measure/height_reference_test.cpp)
forsense3d_test(measure/scanlines_test.cpp)
forsense3d_test(measure/circle_fit_test.cpp)
forsense3d_test(measure/aggregate_test.cpp)
forsense3d_test(measure/segmentation_test.cpp)
forsense3d_test(measure/orientation_test.cpp)
forsense3d_test(measure/section_test.cpp)
forsense3d_test(measure/section_arc_test.cpp)
forsense3d_test(measure/section_outline_test.cpp)
forsense3d_test(measure/section_width_test.cpp)
forsense3d_test(measure/stem_profile_test.cpp)
forsense3d_test(measure/stem_form_test.cpp)
forsense3d_test(measure/stem_taper_test.cpp)
forsense3d_test(measure/profile_fusion_test.cpp)
forsense3d_test(measure/volume_test.cpp)
forsense3d_test(measure/bucking_test.cpp)
forsense3d_test(measure/log_products_test.cpp)
forsense3d_test(results/stem_model_test.cpp)
forsense3d_test(measure/status_test.cpp)
forsense3d_test(walkby/odometry_test.cpp)
forsense3d_test(walkby/measure_capture_test.cpp nlohmann_json::nlohmann_json)
forsense3d_test(measure/grabcut_test.cpp)
forsense3d_test(measure/method_2d_test.cpp)
forsense3d_test(eval/compare_test.cpp)
forsense3d_test(eval/compare_report_test.cpp)
forsense3d_test(eval/error_stats_test.cpp)
forsense3d_test(eval/bins_test.cpp)
forsense3d_test(results/quantity_test.cpp)
forsense3d_test(results/results_test.cpp)
forsense3d_test(results/results_db_test.cpp)
forsense3d_test(results/results_io_test.cpp)
forsense3d_test(walkby/survey_test.cpp)
forsense3d_test(eval/survey_score_test.cpp)
forsense3d_test(results/geopackage_test.cpp)
forsense3d_test(synth/suite_test.cpp)
forsense3d_test(synth/walkby_test.cpp)
forsense3d_test(viz/headless_test.cpp forsense3d_viz)
forsense3d_test(viz/frame_pictures_test.cpp forsense3d_viz opencv_core opencv_imgcodecs)
forsense3d_test(viz/compare_plots_test.cpp forsense3d_viz opencv_core opencv_imgcodecs)
forsense3d_test(viz/survey_report_test.cpp forsense3d_viz)
# It cross-checks the PCD reader with the files PCL's writer makes.
forsense3d_test_executable(point_cloud_test io/point_cloud_test.cpp)
# (PCL's targets compile with -fPIC, which the executables' precompiled header is not made with)
set_target_properties(point_cloud_test PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
target_include_directories(point_cloud_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(point_cloud_test PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(point_cloud_test PRIVATE ${PCL_LIBRARIES})
forsense3d_test(synth/splat_test.cpp)
forsense3d_test(synth/from_cloud_test.cpp)

get_property(groups GLOBAL PROPERTY FORSENSE3D_TEST_GROUPS)
list(REMOVE_DUPLICATES groups)
foreach(group ${groups})
  get_property(sources GLOBAL PROPERTY ${group}_SOURCES)
  get_property(libs GLOBAL PROPERTY ${group}_LIBS)
  forsense3d_test_executable(${group} ${sources})
  if(libs)
    list(REMOVE_DUPLICATES libs)
    target_link_libraries(${group} PRIVATE ${libs})
  endif()
endforeach()

# Inputs the fuzzers found (scripts/fuzz.sh), once fixed, kept in tests/fuzz/regressions/TARGET/
# and replayed through the same target in the suite (under the sanitizers in
# scripts/test.sh --sanitize): fuzz_TARGET.cpp with a plain main() instead of libFuzzer's.
file(GLOB fuzz_regression_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/*)
foreach(dir ${fuzz_regression_dirs})
  get_filename_component(target ${dir} NAME)
  file(GLOB inputs CONFIGURE_DEPENDS ${dir}/*)
  if(IS_DIRECTORY ${dir} AND inputs)
    add_executable(replay_${target} fuzz/fuzz_${target}.cpp fuzz/replay_main.cpp)
    target_link_libraries(replay_${target} PRIVATE forsense3d forsense3d_synth opencv_core
                          opencv_imgcodecs ${FORSENSE3D_LIB_sqlite3} ${FORSENSE3D_LIB_lz4}
                          ${FORSENSE3D_LIB_zstd} ${FORSENSE3D_LIB_bz2} ${FORSENSE3D_LIB_z})
    target_include_directories(replay_${target} PRIVATE ${PROJECT_SOURCE_DIR}/libforsense3d/io/src)
    add_test(NAME FuzzRegressions.${target} COMMAND replay_${target} ${dir})
  endif()
endforeach()

# The code's shape: no function in libforsense3d, tools, viz or datasets over 100 lines but the
# data tables scripts/function-lengths.sh lists (universal-ctags, from scripts/setup.sh).
find_program(FORSENSE3D_CTAGS ctags)
if(FORSENSE3D_CTAGS)
  add_test(NAME CodeShape.NoFunctionOver100Lines
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/function-lengths.sh 100)
endif()
# The layers: a lower layer that includes a higher layer's header does not build.
add_test(NAME CodeShape.AnUpwardIncludeFailsTheBuild
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)

# The Python module's tests (pytest), where the module is built.
if(TARGET forsense3d_python)
  add_test(NAME Python.Pytest
           COMMAND ${FORSENSE3D_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(Python.Pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FORSENSE3D_SOURCE_DIR=${CMAKE_SOURCE_DIR};FORSENSE3D_CLI=$<TARGET_FILE:forsense3d_cli>"
    TIMEOUT 600)
endif()

# The installed package: a fresh prefix, a consumer project built against it (cmake/install.cmake).
if(TARGET forsense3d_shared)
  add_test(NAME Install.AConsumerBuildsAgainstTheInstalledPackage
           COMMAND ${CMAKE_SOURCE_DIR}/tests/install/check_install.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/install-check)
  set_tests_properties(Install.AConsumerBuildsAgainstTheInstalledPackage PROPERTIES TIMEOUT 600)
endif()

# The survey report in a real browser: chromium headless loads it, a screenshot is taken and the
# page's table rows are counted; tidy validates the HTML.
find_program(FORSENSE3D_CHROMIUM chromium)
find_program(FORSENSE3D_TIDY tidy)
if(FORSENSE3D_CHROMIUM AND FORSENSE3D_TIDY)
  add_test(NAME Report.AWalkBysReportLoadsInABrowser
           COMMAND ${CMAKE_SOURCE_DIR}/tests/viz/check_report_in_browser.sh
                   $<TARGET_FILE:forsense3d_cli> ${CMAKE_BINARY_DIR}/report-check)
  set_tests_properties(Report.AWalkBysReportLoadsInABrowser PROPERTIES TIMEOUT 600)
endif()
