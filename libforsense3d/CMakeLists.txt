# The library, one static library per layer, each linking only the layers below it: a header of
# a higher layer is not on a lower layer's include path, so an upward include fails the build.
#   core < io < lifting < measure < results < walkby < eval
# `forsense3d` links them all, for the command line, the tests and the benchmarks.
# (docs/architecture.md)

# forsense3d_layer(NAME SOURCES ... LAYERS below ... PRIVATE_LIBS third-party ...)
function(forsense3d_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;LAYERS;PRIVATE_LIBS" ${ARGN})
  add_library(forsense3d_${name} STATIC ${L_SOURCES})
  target_include_directories(forsense3d_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src)
  target_link_libraries(forsense3d_${name} PUBLIC Eigen3::Eigen ${L_LAYERS} PRIVATE ${L_PRIVATE_LIBS})
  target_compile_options(forsense3d_${name} PRIVATE ${FORSENSE3D_WARNINGS})
  if(name STREQUAL "core" OR name STREQUAL "measure")
    forsense3d_use_pch(forsense3d_${name})
  else()
    forsense3d_use_pch(forsense3d_${name} FROM forsense3d_core)
  endif()
endfunction()

forsense3d_layer(core
  SOURCES
  core/src/allocator.cpp
  core/src/azimuth.cpp
  core/src/camera.cpp
  core/src/colour_registration.cpp
  core/src/module.cpp
  core/src/random.cpp
  core/src/robust_stats.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
# The version and git commit, rewritten at build time when they change.
add_custom_target(forsense3d_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "Recording the version and git commit")
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/version.cpp PROPERTIES GENERATED TRUE)
add_dependencies(forsense3d_core forsense3d_version)
target_link_libraries(forsense3d_core PRIVATE ${CMAKE_DL_LIBS})
# Where core/src/module.cpp looks for the on-demand modules (cmake/modules.cmake): the build
# tree's modules/, and LIBDIR/forsense3d relative to the installed executable, library and
# Python module.
include(GNUInstallDirs)
set(FORSENSE3D_MODULE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/forsense3d CACHE INTERNAL "")
set(FORSENSE3D_PYTHON_INSTALL_DIR lib/python3/dist-packages/forsense3d CACHE INTERNAL "")
file(RELATIVE_PATH FORSENSE3D_MODULES_FROM_BIN /${CMAKE_INSTALL_BINDIR} /${FORSENSE3D_MODULE_INSTALL_DIR})
file(RELATIVE_PATH FORSENSE3D_MODULES_FROM_LIB /${CMAKE_INSTALL_LIBDIR} /${FORSENSE3D_MODULE_INSTALL_DIR})
file(RELATIVE_PATH FORSENSE3D_MODULES_FROM_PYTHON /${FORSENSE3D_PYTHON_INSTALL_DIR}
     /${FORSENSE3D_MODULE_INSTALL_DIR})
set_source_files_properties(core/src/module.cpp PROPERTIES COMPILE_DEFINITIONS
  "FORSENSE3D_BUILD_MODULE_DIR=\"${CMAKE_BINARY_DIR}/modules\";FORSENSE3D_MODULE_DIR_FROM_BIN=\"${FORSENSE3D_MODULES_FROM_BIN}\";FORSENSE3D_MODULE_DIR_FROM_LIB=\"${FORSENSE3D_MODULES_FROM_LIB}\";FORSENSE3D_MODULE_DIR_FROM_PYTHON=\"${FORSENSE3D_MODULES_FROM_PYTHON}\"")

forsense3d_layer(io
  SOURCES
  io/src/atomic_write.cpp
  io/src/bag_from_capture.cpp
  io/src/capture.cpp
  io/src/capture_folder.cpp
  io/src/capture_writer.cpp
  io/src/convert.cpp
  io/src/decompress.cpp
  io/src/image_codec.cpp
  io/src/mcap.cpp
  io/src/pcd.cpp
  io/src/point_cloud.cpp
  io/src/preview.cpp
  io/src/recording.cpp
  io/src/recording_folders.cpp
  io/src/ros1_bag.cpp
  io/src/ros1_bag_writer.cpp
  io/src/ros_message_encoders.cpp
  io/src/ros_messages.cpp
  io/src/ros_recording.cpp
  io/src/rosbag2.cpp
  io/src/arkit_depth.cpp
  io/src/scanner3d_folder.cpp
  io/src/scanner3d_writer.cpp
  io/src/stray_writer.cpp
  io/src/tum_writer.cpp
  io/src/text.cpp
  io/src/truth.cpp
  io/src/video.cpp
  LAYERS forsense3d_core
  PRIVATE_LIBS opencv_core opencv_imgproc PNG::PNG JPEG::JPEG
               nlohmann_json::nlohmann_json ${FORSENSE3D_RECORDING_LIBS})

forsense3d_layer(lifting
  SOURCES
  lifting/src/lifting.cpp
  LAYERS forsense3d_core
  PRIVATE_LIBS opencv_core opencv_imgproc)

forsense3d_layer(measure
  SOURCES
  measure/src/aggregate.cpp
  measure/src/bucking.cpp
  measure/src/chord.cpp
  measure/src/circle_fit.cpp
  measure/src/frame.cpp
  measure/src/grabcut.cpp
  measure/src/gravity.cpp
  measure/src/ground_plane.cpp
  measure/src/height_reference.cpp
  measure/src/log_products.cpp
  measure/src/method_2d.cpp
  measure/src/normals.cpp
  measure/src/normals_pcl.cpp
  measure/src/orientation.cpp
  measure/src/profile_fusion.cpp
  measure/src/scanlines.cpp
  measure/src/scene_gravity.cpp
  measure/src/section.cpp
  measure/src/section_arc.cpp
  measure/src/section_outline.cpp
  measure/src/section_width.cpp
  measure/src/segmentation.cpp
  measure/src/status.cpp
  measure/src/stem_form.cpp
  measure/src/stem_profile.cpp
  measure/src/stem_taper.cpp
  measure/src/volume.cpp
  LAYERS forsense3d_lifting forsense3d_io
  PRIVATE_LIBS opencv_core opencv_imgproc nlohmann_json::nlohmann_json TBB::tbb
               ${FORSENSE3D_PCL_RUNTIME} Ceres::ceres)
# PCL's templates are instantiated in ground_plane.cpp and normals_pcl.cpp (PCL_NO_PRECOMPILE):
# only libpcl_common is linked (FORSENSE3D_PCL_RUNTIME, CMakeLists.txt).
target_include_directories(forsense3d_measure SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

forsense3d_layer(results
  SOURCES
  results/src/geopackage.cpp
  results/src/quantity.cpp
  results/src/results.cpp
  results/src/results_db.cpp
  results/src/results_io.cpp
  results/src/stem_model.cpp
  results/src/stem_rows_io.cpp
  LAYERS forsense3d_measure
  PRIVATE_LIBS nlohmann_json::nlohmann_json ${FORSENSE3D_LIB_sqlite3})

forsense3d_layer(walkby
  SOURCES
  walkby/src/frame_rows.cpp
  walkby/src/measure_capture.cpp
  walkby/src/odometry.cpp
  walkby/src/options_json.cpp
  walkby/src/survey.cpp
  walkby/src/tracker.cpp
  LAYERS forsense3d_results
  PRIVATE_LIBS nlohmann_json::nlohmann_json TBB::tbb)

forsense3d_layer(eval
  SOURCES
  eval/src/bins.cpp
  eval/src/compare.cpp
  eval/src/compare_report.cpp
  eval/src/error_stats.cpp
  eval/src/survey_score.cpp
  LAYERS forsense3d_walkby)

add_library(forsense3d INTERFACE)
target_link_libraries(forsense3d INTERFACE forsense3d_eval)

# The layers' check (cmake/check_layers.cmake): a file that includes a measure header builds
# above the measure layer and does not in the io layer.
add_library(forsense3d_layer_check STATIC EXCLUDE_FROM_ALL
  ${PROJECT_SOURCE_DIR}/tests/layers/io_includes_measure.cpp)
target_link_libraries(forsense3d_layer_check PRIVATE forsense3d_io)
add_library(forsense3d_layer_check_above STATIC EXCLUDE_FROM_ALL
  ${PROJECT_SOURCE_DIR}/tests/layers/io_includes_measure.cpp)
target_link_libraries(forsense3d_layer_check_above PRIVATE forsense3d_measure)
