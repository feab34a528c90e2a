cmake_minimum_required(VERSION 3.18)
# C is enabled because VTK 9.1's CMake config needs it (MPI::MPI_C).
project(forsense3d VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The layers' static libraries are also linked into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FORSENSE3D_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FORSENSE3D_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(FORSENSE3D_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(FORSENSE3D_SANITIZE)
  # scripts/test.sh --sanitize: a separate build folder; any report fails the test that made it.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # The sloppiness ccache needs to cache a build with precompiled headers.
  set(FORSENSE3D_CCACHE ${CMAKE_COMMAND} -E env
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${FORSENSE3D_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FORSENSE3D_CCACHE})
endif()

# The standard library and Eigen precompiled (cmake/pch/forsense3d_pch.hpp) and reused: a
# third of each file's compile time was parsing them. A precompiled header is only used with
# the flags it was made with, so there is one per kind of target: forsense3d_core's for the
# libraries, forsense3d_cli's for the executables (-fPIE), and their own for the two libraries
# built with OpenMP (measure, through Ceres, and synth).
#   forsense3d_use_pch(TARGET [FROM OTHER]): TARGET's own, or OTHER's.
option(FORSENSE3D_PCH "Precompile the common headers" ON)
function(forsense3d_use_pch target)
  cmake_parse_arguments(P "" "FROM" "" ${ARGN})
  # (not in the fuzzing build: clang refuses a header made with other options, where gcc only
  # warns and parses the headers again)
  if(NOT FORSENSE3D_PCH OR FORSENSE3D_FUZZ)
    return()
  endif()
  if(P_FROM)
    target_precompile_headers(${target} REUSE_FROM ${P_FROM})
  else()
    target_precompile_headers(${target} PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/forsense3d_pch.hpp)
  endif()
endfunction()

# A square root is one instruction that sets no errno (its argument is never negative where
# the code takes it, or the NaN it gives is the answer), so that the loops that take one
# vectorise. It changes no value: only whether errno is written.
add_compile_options(-fno-math-errno)

set(FORSENSE3D_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# A clean build prints no warning, and CI keeps it so (scripts/test.sh sets this when CI=true).
option(FORSENSE3D_WERROR "Treat the project's warnings as errors" OFF)
if(FORSENSE3D_WERROR)
  list(APPEND FORSENSE3D_WARNINGS -Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio rgbd)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP)
find_package(Ceres REQUIRED)
find_package(CLI11 REQUIRED)
# oneTBB: the capture's frames, the odometry's chunks and a batch's recordings run on it.
find_package(TBB REQUIRED COMPONENTS tbb)
# Only the components the library uses, to keep configuring and linking light. The library
# instantiates PCL's templates from its headers (PCL_NO_PRECOMPILE) and links only
# libpcl_common (FORSENSE3D_PCL_RUNTIME, with lz4 for FLANN's headers); PCL's io library (it
# needs VTK) is in the on-demand module "ply"; the benchmarks and tests link the rest.
find_package(PCL REQUIRED COMPONENTS common features search sample_consensus segmentation kdtree io)
# PNG and JPEG through libpng and libjpeg-turbo (io/src/image_codec.cpp).
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
# Each binary needs only the libraries it uses: fewer to load at every start.
add_link_options(-Wl,--as-needed)
# The recording readers' decompression (bz2, lz4 frames, zstd) and SQLite.
foreach(lib z bz2 lz4 zstd sqlite3)
  find_library(FORSENSE3D_LIB_${lib} ${lib} REQUIRED)
  list(APPEND FORSENSE3D_RECORDING_LIBS ${FORSENSE3D_LIB_${lib}})
endforeach()
# Debian's ROS 1 bag writer (librosbag-storage-dev: its headers pull in pluginlib and
# class_loader from their own folders), in the on-demand module "rosbag" (cmake/modules.cmake).
foreach(lib rosbag_storage roslz4 roscpp_serialization rostime cpp_common console_bridge
            class_loader boost_filesystem)
  find_library(FORSENSE3D_LIB_${lib} ${lib} REQUIRED)
  list(APPEND FORSENSE3D_ROS_LIBS ${FORSENSE3D_LIB_${lib}})
endforeach()
set(FORSENSE3D_PCL_RUNTIME pcl_common ${FORSENSE3D_LIB_lz4})
# The GeoPackage layer of a survey's trees (libgdal-dev), in the on-demand module "gpkg".
find_library(FORSENSE3D_LIB_gdal gdal REQUIRED)
set(FORSENSE3D_ROS_INCLUDE_DIRS /usr/include/pluginlib /usr/include/class_loader
    /usr/include/rcpputils /usr/include/rcutils /usr/include/ament_index_cpp)

# libFuzzer targets for every reader (tests/fuzz/, scripts/fuzz.sh): clang only, in a build
# folder of their own; everything is then built with coverage instrumentation, ASan and UBSan.
option(FORSENSE3D_FUZZ "Build the libFuzzer targets (clang 14: CC=clang-14 CXX=clang++-14)" OFF)
if(FORSENSE3D_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FORSENSE3D_FUZZ needs clang's libFuzzer, not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure a fresh build folder with CC=clang-14 CXX=clang++-14 "
                        "(scripts/fuzz.sh does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(libforsense3d)
add_subdirectory(datasets)
add_subdirectory(viz)
add_subdirectory(tools)
if(NOT FORSENSE3D_SANITIZE AND NOT FORSENSE3D_FUZZ)
  add_subdirectory(tools/python)  # (a sanitized module would not load into python3)
endif()
include(cmake/modules.cmake)  # the on-demand modules (core/module.hpp)
if(NOT FORSENSE3D_SANITIZE AND NOT FORSENSE3D_FUZZ)
  include(cmake/install.cmake)  # cmake --install, cpack (scripts/package.sh)
endif()
if(FORSENSE3D_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(FORSENSE3D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(FORSENSE3D_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
