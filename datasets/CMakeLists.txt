# Synthetic scene generator: ground truth for tests, benchmarks and `forsense3d synth`.
add_library(forsense3d_synth STATIC
  src/from_cloud.cpp
  src/generate.cpp
  src/noise.cpp
  src/presets.cpp
  src/raycast.cpp
  src/scene.cpp
  src/sensors.cpp
  src/splat.cpp
  src/stem.cpp
  src/suite.cpp
  src/walkby.cpp
)
target_include_directories(forsense3d_synth PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(forsense3d_synth PUBLIC forsense3d_lifting forsense3d_io PRIVATE nlohmann_json::nlohmann_json
                      ${FORSENSE3D_PCL_RUNTIME})
target_include_directories(forsense3d_synth SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
if(OpenMP_CXX_FOUND)
  target_link_libraries(forsense3d_synth PRIVATE OpenMP::OpenMP_CXX)
endif()
target_compile_options(forsense3d_synth PRIVATE ${FORSENSE3D_WARNINGS})
forsense3d_use_pch(forsense3d_synth)
