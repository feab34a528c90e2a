# Visualisation (VTK offscreen scenes, overlays, plots). VTK is used here and nowhere else;
# the core library never links it. The renderers come with the visual-debugging work.
add_library(forsense3d_viz INTERFACE)
target_link_libraries(forsense3d_viz INTERFACE forsense3d)
