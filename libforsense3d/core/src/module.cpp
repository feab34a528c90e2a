#include "forsense3d/core/module.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "forsense3d/core/version.hpp"

// Set by CMake (libforsense3d/CMakeLists.txt): the build tree's module folder, and the
// installed one relative to the installed executable, library and Python module.
#ifndef FORSENSE3D_BUILD_MODULE_DIR
#define FORSENSE3D_BUILD_MODULE_DIR ""
#endif
#ifndef FORSENSE3D_MODULE_DIR_FROM_BIN
#define FORSENSE3D_MODULE_DIR_FROM_BIN "../lib/forsense3d"
#endif
#ifndef FORSENSE3D_MODULE_DIR_FROM_LIB
#define FORSENSE3D_MODULE_DIR_FROM_LIB "forsense3d"
#endif
#ifndef FORSENSE3D_MODULE_DIR_FROM_PYTHON
#define FORSENSE3D_MODULE_DIR_FROM_PYTHON "../../../forsense3d"
#endif

namespace forsense3d {
namespace {

namespace fs = std::filesystem;

/// The folder of the executable or shared object this code was linked into.
fs::path OwnFolder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&ModuleBuild), &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  const fs::path self = fs::weakly_canonical(fs::path(info.dli_fname), ec);
  return ec ? fs::path(info.dli_fname).parent_path() : self.parent_path();
}

std::vector<fs::path> Folders() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("FORSENSE3D_MODULE_DIR"); env && *env) {
    out.emplace_back(env);
    return out;
  }
  const fs::path own = OwnFolder();
  if (!own.empty())
    for (const char* rel : {FORSENSE3D_MODULE_DIR_FROM_BIN,
                            FORSENSE3D_MODULE_DIR_FROM_LIB,
                            FORSENSE3D_MODULE_DIR_FROM_PYTHON})
      out.push_back((own / rel).lexically_normal());
  if (*FORSENSE3D_BUILD_MODULE_DIR) out.emplace_back(FORSENSE3D_BUILD_MODULE_DIR);
  return out;
}

/// Loads the module `name`, or throws saying what was tried.
void* Load(const std::string& name) {
  const std::string file = "libforsense3d_module_" + name + ".so";
  std::string tried;
  for (const fs::path& dir : Folders()) {
    const fs::path path = dir / file;
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      tried += "\n  " + path.string() + ": no such file";
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      tried += "\n  " + path.string() + ": " + (why ? why : "cannot be loaded");
      continue;
    }
    using BuildFn = const char* (*)();
    auto build = reinterpret_cast<BuildFn>(dlsym(handle, "forsense3d_module_build"));
    const std::string theirs = build ? build() : "no build entry";
    if (theirs != ModuleBuild()) {
      tried += "\n  " + path.string() + ": from another build (" + theirs + ", this is " +
               ModuleBuild() + ")";
      dlclose(handle);
      continue;
    }
    return handle;
  }
  throw std::runtime_error("the forsense3d module \"" + name + "\" (" + file +
                           ") cannot be loaded; tried:" + tried +
                           "\n(set FORSENSE3D_MODULE_DIR to the folder that holds it)");
}

}  // namespace

const char* ModuleBuild() {
  static const std::string build = VersionLine();
  return build.c_str();
}

void* ModuleSymbol(const std::string& name, const char* symbol) {
  static std::mutex mutex;
  static std::map<std::string, void*> loaded;  // never unloaded: their code may be in use
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = loaded.find(name);
  if (it == loaded.end()) it = loaded.emplace(name, Load(name)).first;
  void* address = dlsym(it->second, symbol);
  if (!address)
    throw std::runtime_error("the forsense3d module \"" + name + "\" has no entry " + symbol);
  return address;
}

}  // namespace forsense3d
