// On-demand modules: the parts of forsense3d that need a heavy library (VTK for pictures, GDAL
// for GeoPackage, OpenCV's video encoders, PCL's PLY reader) are shared objects of their own,
// loaded by the first call that needs one. A command that does not draw, write a GeoPackage or
// read a PLY file never loads those libraries, so it starts at once (about 300 shared
// libraries fewer at every start; benchmarks/startup.sh times it).
//
// A module is libforsense3d_module_NAME.so. It is looked for in $FORSENSE3D_MODULE_DIR when
// that is set, else beside the installed files (LIBDIR/forsense3d, found from where the
// executable, libforsense3d.so or the Python module lies), else in the build tree's modules/.
// Each module says which build it is from; one from another build is refused.
#pragma once

#include <string>

namespace forsense3d {

/// The address of the C symbol `symbol` in the module `name`, loading it on first use (then
/// kept loaded; safe from several threads). Throws std::runtime_error naming the module, the
/// folders tried and why each failed (missing file, a library it needs, another build).
void* ModuleSymbol(const std::string& name, const char* symbol);

/// ModuleSymbol as a function of type `Signature`, e.g. ModuleFunction<int(double)>("m", "f").
template <typename Signature>
Signature* ModuleFunction(const std::string& name, const char* symbol) {
  return reinterpret_cast<Signature*>(ModuleSymbol(name, symbol));
}

/// The string a module's forsense3d_module_build() returns: the loader's own, so that only a
/// module of the same build is used.
const char* ModuleBuild();

}  // namespace forsense3d

/// Defines the entry each module exports for the build check (in one source of the module).
#define FORSENSE3D_MODULE_BUILD_ENTRY                                                       \
  extern "C" __attribute__((visibility("default"))) const char* forsense3d_module_build() { \
    return forsense3d::ModuleBuild();                                                       \
  }
