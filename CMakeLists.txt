cmake_minimum_required(VERSION 3.18)
# C is enabled because VTK 9.1's CMake config needs it (MPI::MPI_C).
project(forsense3d VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FORSENSE3D_BUILD_TESTS "Build the GoogleTest suite" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(FORSENSE3D_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio rgbd)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP)
find_package(Ceres REQUIRED)
find_package(CLI11 REQUIRED)
# Only the components the library uses, to keep configuring and linking light.
find_package(PCL REQUIRED COMPONENTS common features search sample_consensus segmentation kdtree io)
# The recording readers' decompression (bz2, lz4 frames, zstd) and Debian's ROS 1 bag writer
# (librosbag-storage-dev: its headers pull in pluginlib and class_loader from their own folders).
foreach(lib z bz2 lz4 zstd sqlite3 rosbag_storage roslz4 roscpp_serialization rostime cpp_common
            console_bridge class_loader boost_filesystem)
  find_library(FORSENSE3D_LIB_${lib} ${lib} REQUIRED)
  list(APPEND FORSENSE3D_RECORDING_LIBS ${FORSENSE3D_LIB_${lib}})
endforeach()
# The GeoPackage layer of a survey's trees (libgdal-dev; only src/pipeline/geopackage.cpp).
find_library(FORSENSE3D_LIB_gdal gdal REQUIRED)
set(FORSENSE3D_ROS_INCLUDE_DIRS /usr/include/pluginlib /usr/include/class_loader
    /usr/include/rcpputils /usr/include/rcutils /usr/include/ament_index_cpp)

add_subdirectory(libforsense3d)
add_subdirectory(datasets)
add_subdirectory(viz)
add_subdirectory(tools)
add_subdirectory(benchmarks)

if(FORSENSE3D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
