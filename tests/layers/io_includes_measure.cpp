// Built by the CodeShape.AnUpwardIncludeFailsTheBuild test (cmake/check_layers.cmake): above the
// measure layer it builds; in the io layer (forsense3d_io), which cannot see the measure
// layer's headers, the include must fail.
#include "forsense3d/measure/frame.hpp"

namespace forsense3d {
int LayerCheck() { return 0; }
}  // namespace forsense3d
