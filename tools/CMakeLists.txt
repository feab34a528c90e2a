add_executable(forsense3d_cli
  main.cpp
  cmd_info.cpp
  cmd_synth.cpp
  cmd_measure.cpp
  cmd_lut.cpp
  cmd_compare.cpp
  cmd_render.cpp
  cmd_convert.cpp
  cmd_db.cpp
  cmd_report.cpp
  drawing.cpp
  method_options.cpp
)
set_target_properties(forsense3d_cli PROPERTIES OUTPUT_NAME forsense3d)
# forsense3d_viz only for its headers: its code (VTK) is the module "drawing" (drawing.hpp).
target_include_directories(forsense3d_cli PRIVATE
  $<TARGET_PROPERTY:forsense3d_viz,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(forsense3d_cli PRIVATE forsense3d forsense3d_synth CLI11::CLI11 TBB::tbb
                      nlohmann_json::nlohmann_json)
target_compile_options(forsense3d_cli PRIVATE ${FORSENSE3D_WARNINGS})
forsense3d_use_pch(forsense3d_cli)
