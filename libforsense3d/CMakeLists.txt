add_library(forsense3d STATIC
  src/core/camera.cpp
  src/core/random.cpp
  src/io/atomic_write.cpp
  src/io/capture.cpp
  src/io/preview.cpp
  src/io/truth.cpp
  src/lifting/lifting.cpp
  src/measure/chord.cpp
)
target_include_directories(forsense3d
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(forsense3d
  PUBLIC Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_options(forsense3d PRIVATE ${FORSENSE3D_WARNINGS})
