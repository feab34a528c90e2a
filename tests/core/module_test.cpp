#include "forsense3d/core/module.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

namespace forsense3d {
namespace {

/// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = std::make_unique<std::string>(old);
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::unique_ptr<std::string> old_;
};

TEST(ModuleSymbol, LoadsABuiltModuleOfThisBuildAndFindsItsEntry) {
  // The build tree's modules/ (this test lives in the build tree).
  void* entry = ModuleSymbol("gpkg", "forsense3d_write_trees_geopackage");
  EXPECT_NE(entry, nullptr);
  // Loaded once: the same address again.
  EXPECT_EQ(ModuleSymbol("gpkg", "forsense3d_write_trees_geopackage"), entry);
  using Build = const char* (*)();
  auto build = reinterpret_cast<Build>(ModuleSymbol("gpkg", "forsense3d_module_build"));
  EXPECT_STREQ(build(), ModuleBuild());
}

TEST(ModuleSymbol, AMissingEntryIsNamed) {
  try {
    ModuleSymbol("video", "no_such_entry");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_entry"), std::string::npos) << e.what();
  }
}

TEST(ModuleSymbol, AModuleThatCannotBeFoundSaysWhereItLooked) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / "forsense3d-no-modules").string();
  const ScopedEnv env("FORSENSE3D_MODULE_DIR", dir);
  try {
    ModuleSymbol("no_such_module", "entry");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("libforsense3d_module_no_such_module.so"), std::string::npos) << what;
    EXPECT_NE(what.find(dir), std::string::npos) << what;
    EXPECT_NE(what.find("FORSENSE3D_MODULE_DIR"), std::string::npos) << what;
  }
}

TEST(ModuleSymbol, AModuleOfAnotherBuildIsRefused) {
  // A shared object with another build string under a module's name.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "forsense3d-other-build-module";
  std::filesystem::create_directories(dir);
  const std::string src = (dir / "other.c").string();
  {
    std::FILE* f = std::fopen(src.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("const char* forsense3d_module_build(void) { return \"forsense3d 0.0.0\"; }\n", f);
    std::fclose(f);
  }
  const std::string so = (dir / "libforsense3d_module_other.so").string();
  const std::string cc = "cc -shared -fPIC -o '" + so + "' '" + src + "' 2>/dev/null";
  if (std::system(cc.c_str()) != 0) GTEST_SKIP() << "no C compiler to build the test module";
  const ScopedEnv env("FORSENSE3D_MODULE_DIR", dir.string());
  try {
    ModuleSymbol("other", "anything");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("from another build (forsense3d 0.0.0"), std::string::npos) << what;
  }
  std::filesystem::remove_all(dir);
}

TEST(ModuleSymbol, TheCommandLineStartsWithoutTheHeavyLibraries) {
  // The dynamic loader's list of what the executable loads at its start (before any module).
  const std::string cmd = "LD_TRACE_LOADED_OBJECTS=1 '" + std::string(FORSENSE3D_CLI) + "'";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  ASSERT_TRUE(pipe);
  std::string loaded;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe.get())) loaded += buf.data();
  ASSERT_NE(loaded.find("libc.so"), std::string::npos) << loaded;
  for (const char* heavy : {"libvtk",
                            "libgdal",
                            "libopencv_imgcodecs",
                            "libopencv_videoio",
                            "libpcl_io",
                            "libpcl_segmentation",
                            "libpcl_features",
                            "librosbag_storage",
                            "libavcodec",
                            "libgst"})
    EXPECT_EQ(loaded.find(heavy), std::string::npos) << heavy << " is loaded at start:\n" << loaded;
}

}  // namespace
}  // namespace forsense3d
