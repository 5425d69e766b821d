#pragma once
/// \file Vocabulary types shared by all modules: points, vectors, 3x3 matrices (Eigen).

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <Eigen/LU>        // determinant(), inverse() of Mat3d
#include <array>
#include <cstdint>
#include <limits>

namespace vrf {

using Vec3f = Eigen::Vector3f;  ///< Storage precision: node coordinates and field values.
using Vec3d = Eigen::Vector3d;  ///< Compute precision: gradients, eigen-analysis, geometry tests.
using Mat3d = Eigen::Matrix3d;  ///< Velocity gradient J_ij = du_i/dx_j (row = component).

/// Axis-aligned bounding box in storage precision.
struct Bounds3f {
  Vec3f lower{Vec3f::Constant(std::numeric_limits<float>::infinity())};
  Vec3f upper{Vec3f::Constant(-std::numeric_limits<float>::infinity())};

  bool empty() const { return (lower.array() > upper.array()).any(); }
  void extend(const Vec3f& p) {
    lower = lower.cwiseMin(p);
    upper = upper.cwiseMax(p);
  }
  void extend(const Bounds3f& b) {
    lower = lower.cwiseMin(b.lower);
    upper = upper.cwiseMax(b.upper);
  }
};

}  // namespace vrf
