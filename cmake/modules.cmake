# The on-demand modules (libforsense3d/core/include/forsense3d/core/module.hpp): each part that
# needs a heavy library is a shared object loaded by the first call that needs it, so that the
# command line, the tests and the Python module start without VTK, GDAL, OpenCV's video and
# image-format libraries or PCL's io library. Built into ${CMAKE_BINARY_DIR}/modules and
# installed into LIBDIR/forsense3d.
#
# forsense3d_module(NAME SOURCES ... LIBS ...): libforsense3d_module_NAME.so. The layers' code it
# uses is linked in from their static libraries, hidden (--exclude-libs), so that a module uses
# its own copy and not, say, the Python module's.
add_custom_target(forsense3d_modules)
function(forsense3d_module name)
  cmake_parse_arguments(M "" "" "SOURCES;LIBS" ${ARGN})
  set(target forsense3d_module_${name})
  add_library(${target} MODULE ${M_SOURCES})
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/modules)
  target_link_libraries(${target} PRIVATE ${M_LIBS})
  target_link_options(${target} PRIVATE -Wl,--exclude-libs,ALL)
  if(NOT FORSENSE3D_SANITIZE AND NOT FORSENSE3D_FUZZ)
    # (under the sanitizers the executable holds their runtime, which clang links statically)
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
  target_compile_options(${target} PRIVATE ${FORSENSE3D_WARNINGS})
  add_dependencies(forsense3d_modules ${target})
  if(NOT FORSENSE3D_SANITIZE AND NOT FORSENSE3D_FUZZ)
    install(TARGETS ${target} LIBRARY DESTINATION ${FORSENSE3D_MODULE_INSTALL_DIR})
  endif()
endfunction()

# GeoPackage through GDAL (results/geopackage.hpp).
forsense3d_module(gpkg
  SOURCES ${PROJECT_SOURCE_DIR}/libforsense3d/results/src/geopackage_gdal.cpp
  LIBS forsense3d_results ${FORSENSE3D_LIB_gdal})
# MP4 video through OpenCV's videoio (io/src/video.hpp).
forsense3d_module(video
  SOURCES ${PROJECT_SOURCE_DIR}/libforsense3d/io/src/video_module.cpp
  LIBS forsense3d_core opencv_core opencv_videoio)
# ROS 1 bags through Debian's rosbag storage library (io/ros1_bag_writer.hpp).
forsense3d_module(rosbag
  SOURCES ${PROJECT_SOURCE_DIR}/libforsense3d/io/src/ros1_bag_writer_rosbag.cpp
  LIBS forsense3d_io ${FORSENSE3D_ROS_LIBS})
target_include_directories(forsense3d_module_rosbag SYSTEM PRIVATE ${FORSENSE3D_ROS_INCLUDE_DIRS}
                           ${PROJECT_SOURCE_DIR}/libforsense3d/io/src)
# PLY through PCL's io library (io/point_cloud.hpp ReadPly).
forsense3d_module(ply
  SOURCES ${PROJECT_SOURCE_DIR}/libforsense3d/io/src/point_cloud_pcl.cpp
  LIBS forsense3d_io pcl_common pcl_io)
target_include_directories(forsense3d_module_ply SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# Camera poses from the depth frames through OpenCV contrib's rgbd ICP (walkby/odometry.hpp).
forsense3d_module(odometry
  SOURCES ${PROJECT_SOURCE_DIR}/libforsense3d/walkby/src/odometry_icp.cpp
  LIBS forsense3d_walkby opencv_core opencv_rgbd TBB::tbb)
target_include_directories(forsense3d_module_odometry PRIVATE
                           ${PROJECT_SOURCE_DIR}/libforsense3d/walkby/src)
# The command line's pictures, plots and report (tools/drawing.hpp).
forsense3d_module(drawing
  SOURCES ${PROJECT_SOURCE_DIR}/tools/drawing_module.cpp
  LIBS forsense3d_viz)

# Whatever runs the library's code from the build tree needs the modules built (an interface
# library's dependencies pass to the targets that link it).
add_dependencies(forsense3d forsense3d_modules)
foreach(user forsense3d_cli forsense3d_python)
  if(TARGET ${user})
    add_dependencies(${user} forsense3d_modules)
  endif()
endforeach()
