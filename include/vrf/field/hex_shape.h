#pragma once
/// \file Trilinear isoparametric hexahedron: shape functions, their parametric derivatives and the
/// per-corner Jacobians that the nodal gradient is built from. Parametric coordinates
/// xi = (r, s, t) lie in [0,1]^3 and node i sits at xi = mesh::kHexCorner[i] (VTK_HEXAHEDRON).
/// Everything here is header-inline: the renderer evaluates it per sample.

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <cstddef>

#include "vrf/core/types.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::field {

/// Trilinear weights N_i(xi) of the eight nodes at parametric point `xi` (sum to 1).
inline std::array<double, 8> hexShape(const Vec3d& xi) {
  // N_i = f_r f_s f_t with f = x or 1 - x per kHexCorner, multiplied in that order; the four
  // (r, s) products are shared by the bottom and top nodes (one multiply each, same bits).
  const double r1 = xi.x(), s1 = xi.y(), t1 = xi.z();
  const double r0 = 1.0 - r1, s0 = 1.0 - s1, t0 = 1.0 - t1;
  const double rs00 = r0 * s0, rs10 = r1 * s0, rs11 = r1 * s1, rs01 = r0 * s1;
  return {rs00 * t0, rs10 * t0, rs11 * t0, rs01 * t0, rs00 * t1, rs10 * t1, rs11 * t1, rs01 * t1};
}

/// Parametric derivatives dN_i/dxi_a of the eight shape functions at `xi` (row i, column a).
inline std::array<Vec3d, 8> hexShapeDerivatives(const Vec3d& xi) {
  std::array<Vec3d, 8> dn{};
  for (std::size_t i = 0; i < 8; ++i) {
    std::array<double, 3> f{};   // 1-D factor per axis
    std::array<double, 3> df{};  // its derivative
    for (std::size_t a = 0; a < 3; ++a) {
      const double x = xi[static_cast<Eigen::Index>(a)];
      f[a] = mesh::kHexCorner[i][a] ? x : 1.0 - x;
      df[a] = mesh::kHexCorner[i][a] ? 1.0 : -1.0;
    }
    dn[i] = Vec3d(df[0] * f[1] * f[2], f[0] * df[1] * f[2], f[0] * f[1] * df[2]);
  }
  return dn;
}

/// d(field)/d(xi) of a nodal vector field at the point whose shape derivatives are `dn`:
/// column a = sum_i values[i] * dN_i/dxi_a. With the node coordinates this is the map Jacobian
/// dx/dxi; with the velocities it is du/dxi.
inline Mat3d hexParametricGradient(const std::array<Vec3d, 8>& values, const std::array<Vec3d, 8>& dn) {
  Mat3d g = Mat3d::Zero();
  for (std::size_t i = 0; i < 8; ++i) g += values[i] * dn[i].transpose();
  return g;
}

/// Node of the hex that differs from corner `corner` in parametric axis `axis` (the edge
/// neighbour), VTK_HEXAHEDRON numbering. Constant-time table instead of a search.
inline constexpr std::array<std::array<int, 3>, 8> kHexEdgeNeighbour{{
    {1, 3, 4}, {0, 2, 5}, {3, 1, 6}, {2, 0, 7}, {5, 7, 0}, {4, 6, 1}, {7, 5, 2}, {6, 4, 3}}};

/// Edge-difference Jacobian of a nodal vector field at a corner: column a = d(values)/dxi_a
/// there, which for a trilinear map is exactly the difference along the edge leaving the corner
/// in +xi_a (sign flipped where the corner sits at xi_a = 1). Only four nodes are read.
inline Mat3d hexCornerParametricGradient(const std::array<Vec3d, 8>& values, int corner) {
  Mat3d g;
  const auto c = static_cast<std::size_t>(corner);
  for (std::size_t a = 0; a < 3; ++a) {
    const auto other = static_cast<std::size_t>(kHexEdgeNeighbour[c][a]);
    const double sign = mesh::kHexCorner[c][a] ? -1.0 : 1.0;
    g.col(static_cast<Eigen::Index>(a)) = sign * (values[other] - values[c]);
  }
  return g;
}

/// Physical gradient J = (du/dxi)(dx/dxi)^-1 at one point from the two parametric gradients;
/// returns the determinant of dx/dxi in `det` (J is left unspecified when det <= 0).
inline Mat3d physicalGradient(const Mat3d& dudxi, const Mat3d& dxdxi, double& det) {
  det = dxdxi.determinant();
  if (!(det > 0.0)) return Mat3d::Zero();
  // Adjugate / det is the 3x3 inverse without pivoting; the map is valid (det > 0) here.
  Mat3d adj;
  adj.row(0) = dxdxi.col(1).cross(dxdxi.col(2)).transpose();
  adj.row(1) = dxdxi.col(2).cross(dxdxi.col(0)).transpose();
  adj.row(2) = dxdxi.col(0).cross(dxdxi.col(1)).transpose();
  return dudxi * adj / det;
}

}  // namespace vrf::field
