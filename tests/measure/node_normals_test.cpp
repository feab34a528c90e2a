#include "node_normals.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "forsense3d/core/random.hpp"
#include "forsense3d/core/simd.hpp"

namespace forsense3d {
namespace {

// Box means with NaNs among them, on lattices whose widths leave every remainder of eight
// (the vector loop's tail), at tangent reaches of one and two nodes: each node's normal has the
// bits of Eigen's expressions (as ComputeNormals computed them node by node), NaN where they
// give none, whichever version of the loop runs.
TEST(NodeNormalsRow, GivesEigensBitsForEveryNode) {
  Random rng(5);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const int gw : {3, 5, 9, 16, 17, 23, 40}) {
    for (const int kn : {1, 2}) {
      const int gh = 2 * kn + 3;
      if (gw <= 2 * kn) continue;
      std::vector<float> mx, my, mz;
      for (int i = 0; i < gw * gh; ++i) {
        const bool hole = rng.Uniform() < 0.04;
        mx.push_back(static_cast<float>(rng.Uniform(-1.0, 1.0)));
        my.push_back(static_cast<float>(rng.Uniform(-1.0, 1.0)));
        mz.push_back(hole ? nan : static_cast<float>(rng.Uniform(0.5, 4.0)));
      }
      // A node with both tangents equal (a zero cross product) in the middle row.
      const int gv = kn + 1, mid = gv * gw + gw / 2;
      if (gw / 2 - kn >= 0 && gw / 2 + kn < gw) {
        for (const int j : {mid - kn, mid + kn, mid - kn * gw, mid + kn * gw})
          mx[j] = 0.5f, my[j] = 0.25f, mz[j] = 2.0f;
      }
      int nans = 0, normals = 0;
      for (int row = kn; row < gh - kn; ++row) {
        std::vector<float> out(3 * static_cast<size_t>(gw), -7.0f);
        detail::NodeNormalsRow(mx.data(), my.data(), mz.data(), gw, row, kn, out.data());
        auto at = [&](int gu, int v) {
          const int i = v * gw + gu;
          return Eigen::Vector3f(mx[i], my[i], mz[i]);
        };
        for (int gu = 0; gu < gw; ++gu) {
          const float* const got = &out[3 * static_cast<size_t>(gu)];
          if (gu < kn || gu >= gw - kn) {  // not written
            EXPECT_EQ(got[0], -7.0f) << gu;
            continue;
          }
          Eigen::Vector3f expected(nan, nan, nan);
          const Eigen::Vector3f pl = at(gu - kn, row), pr = at(gu + kn, row), pu = at(gu, row - kn),
                                pd = at(gu, row + kn), pc = at(gu, row);
          if (pl.z() == pl.z() && pr.z() == pr.z() && pu.z() == pu.z() && pd.z() == pd.z() &&
              pc.z() == pc.z()) {
            const Eigen::Vector3f tu = pr - pl, tv = pd - pu;
            Eigen::Vector3f n = tu.cross(tv);
            const float len = n.norm();
            if (len > 0.0f) {
              n /= len;
              if (n.dot(pc) > 0.0f) n = -n;
              expected = n;
            }
          }
          uint32_t expected_bits[3] = {}, got_bits[3] = {};
          std::memcpy(expected_bits, expected.data(), sizeof expected_bits);
          std::memcpy(got_bits, got, sizeof got_bits);
          EXPECT_TRUE(expected_bits[0] == got_bits[0] && expected_bits[1] == got_bits[1] &&
                      expected_bits[2] == got_bits[2])
              << gw << " wide, kn " << kn << ", node " << gu << " of row " << row << " ("
              << (RunsAvx2Clones() ? "AVX2" : "baseline") << " version)";
          (expected.x() == expected.x() ? normals : nans) += 1;
        }
      }
      if (gw >= 16) EXPECT_GT(normals, 2 * nans) << gw << " wide, kn " << kn;
    }
  }
}

}  // namespace
}  // namespace forsense3d
