#include "drawing.hpp"

#include "forsense3d/core/module.hpp"

namespace forsense3d::tools {

const Drawing& LoadDrawing() {
  static const Drawing* drawing =
      ModuleFunction<const Drawing*()>("drawing", "forsense3d_drawing")();
  return *drawing;
}

}  // namespace forsense3d::tools
