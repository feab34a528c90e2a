// The headers nearly every translation unit of forsense3d parses, precompiled once
// (CMakeLists.txt: FORSENSE3D_PCH) and reused by the library's layers, the command line, the
// tests and the benchmarks. Only the standard library and Eigen's core: the heavy libraries
// (PCL, VTK, OpenCV, Ceres) stay in the few .cpp files that use them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>
