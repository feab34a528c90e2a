add_library(forsense3d STATIC
  src/core/allocator.cpp
  src/core/azimuth.cpp
  src/core/camera.cpp
  src/core/random.cpp
  src/core/robust_stats.cpp
  src/io/atomic_write.cpp
  src/io/capture.cpp
  src/io/capture_writer.cpp
  src/io/pcd.cpp
  src/io/point_cloud.cpp
  src/io/point_cloud_pcl.cpp
  src/io/preview.cpp
  src/io/decompress.cpp
  src/io/bag_from_capture.cpp
  src/io/ros1_bag.cpp
  src/io/ros1_bag_writer.cpp
  src/io/ros_messages.cpp
  src/io/recording.cpp
  src/io/ros_recording.cpp
  src/io/stray_writer.cpp
  src/io/recording_folders.cpp
  src/io/rosbag2.cpp
  src/io/mcap.cpp
  src/io/truth.cpp
  src/lifting/lifting.cpp
  src/pipeline/bins.cpp
  src/pipeline/compare.cpp
  src/pipeline/compare_report.cpp
  src/pipeline/error_stats.cpp
  src/pipeline/geopackage.cpp
  src/pipeline/log_products.cpp
  src/pipeline/measure_capture.cpp
  src/pipeline/odometry.cpp
  src/pipeline/results.cpp
  src/pipeline/results_io.cpp
  src/pipeline/stem_rows_io.cpp
  src/pipeline/survey.cpp
  src/pipeline/stem_model.cpp
  src/pipeline/results_db.cpp
  src/measure/aggregate.cpp
  src/measure/chord.cpp
  src/measure/circle_fit.cpp
  src/measure/frame.cpp
  src/measure/grabcut.cpp
  src/measure/method_2d.cpp
  src/measure/gravity.cpp
  src/measure/scene_gravity.cpp
  src/measure/height_reference.cpp
  src/measure/ground_plane.cpp
  src/measure/normals.cpp
  src/measure/normals_pcl.cpp
  src/measure/orientation.cpp
  src/measure/scanlines.cpp
  src/measure/section.cpp
  src/measure/section_arc.cpp
  src/measure/section_outline.cpp
  src/measure/section_width.cpp
  src/measure/stem_profile.cpp
  src/measure/stem_form.cpp
  src/measure/stem_taper.cpp
  src/measure/profile_fusion.cpp
  src/measure/volume.cpp
  src/measure/bucking.cpp
  src/measure/segmentation.cpp
  src/measure/status.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
)
# The version and git commit, rewritten at build time when they change.
add_custom_target(forsense3d_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "Recording the version and git commit")
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/version.cpp PROPERTIES GENERATED TRUE)
add_dependencies(forsense3d forsense3d_version)
target_include_directories(forsense3d
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(forsense3d
  PUBLIC Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_rgbd nlohmann_json::nlohmann_json
          TBB::tbb ${PCL_LIBRARIES} Ceres::ceres ${FORSENSE3D_RECORDING_LIBS} ${FORSENSE3D_LIB_gdal})
target_include_directories(forsense3d SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(forsense3d PRIVATE ${PCL_DEFINITIONS})
# Only src/io/ros1_bag_writer.cpp includes the ROS headers.
set_source_files_properties(src/io/ros1_bag_writer.cpp PROPERTIES
  INCLUDE_DIRECTORIES "${FORSENSE3D_ROS_INCLUDE_DIRS}")
target_compile_options(forsense3d PRIVATE ${FORSENSE3D_WARNINGS})
