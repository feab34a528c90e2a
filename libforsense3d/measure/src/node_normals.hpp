// ComputeNormals' step from the box means to the nodes' normals (Xiang et al. 2025, Eqs. 2-3),
// private to the library; its own test pins its bits to Eigen's expressions.
#pragma once

namespace forsense3d::detail {

/// The normals of the nodes gu in [kn, gw - kn) of lattice row gv (kn <= gv < gh - kn) from the
/// box means (mx, my, mz, row-major, gw wide), as x, y, z floats per node into `out` (the row's
/// first node at out[0]; the kn nodes at either end are not written): n = T_u x T_v / |T_u x
/// T_v| with T_u = P(gu + kn) - P(gu - kn) and T_v = P(gv + kn) - P(gv - kn), facing the camera
/// (n . P <= 0), NaN where one of the five means is NaN or the product is 0. The same bits as
/// Eigen's expressions on Vector3f (tu.cross(tv), n.norm(), n /= len, n.dot(pc) > 0, -n),
/// whichever version of the loop runs.
void NodeNormalsRow(
    const float* mx, const float* my, const float* mz, int gw, int gv, int kn, float* out);

}  // namespace forsense3d::detail
