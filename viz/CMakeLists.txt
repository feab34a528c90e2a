# Visualisation: VTK offscreen scenes and charts, OpenCV overlays. VTK is used here and nowhere
# else; the core library never links it.
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersSources RenderingCore
             RenderingOpenGL2 RenderingFreeType RenderingContextOpenGL2 ChartsCore
             ViewsContext2D IOImage InteractionStyle)
add_library(forsense3d_viz STATIC
  src/arcs.cpp
  src/compare_plots.cpp
  src/frame_pictures.cpp
  src/headless.cpp
  src/overlay_2d.cpp
  src/profile_plot.cpp
  src/scene_3d.cpp
  src/survey_report.cpp
  src/vtk_util.cpp
)
target_include_directories(forsense3d_viz
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(forsense3d_viz PUBLIC forsense3d_eval
                      PRIVATE ${VTK_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs)
vtk_module_autoinit(TARGETS forsense3d_viz MODULES ${VTK_LIBRARIES})
target_compile_options(forsense3d_viz PRIVATE ${FORSENSE3D_WARNINGS})
forsense3d_use_pch(forsense3d_viz FROM forsense3d_core)
