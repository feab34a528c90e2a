#include "drawing.hpp"

#include "forsense3d/core/module.hpp"

namespace forsense3d::tools {

const Drawing& LoadDrawing() {
  using Entry = const Drawing* (*)();
  static const Drawing* drawing =
      reinterpret_cast<Entry>(ModuleSymbol("drawing", "forsense3d_drawing"))();
  return *drawing;
}

}  // namespace forsense3d::tools
