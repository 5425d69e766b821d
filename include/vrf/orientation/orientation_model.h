#pragma once
/// \file The orientation model as the renderer uses it: method (tensor | eigen), placement
/// (per node | per sample), parameters, reference scales measured from the data, and the
/// functions that turn the 8 nodal values of a cell plus trilinear weights into a state.
///
/// Placements (docs/model.md §2.5):
///  - Sample (default, recommended): interpolate J (and u) trilinearly to the sample, then run the
///    method there. Eigenvectors are never interpolated, so the state is as smooth as the blend of
///    §2.6 allows.
///  - Node (the 2012 paper's way): run the method at the nodes, store per node the state, and at a
///    sample take the dominant pure state of the cell's nodes: kind k* = argmax of the
///    trilinear-weighted kind weights (ORIENTED, TUMBLING, ISO), vector = principal eigenvector of
///    the sign-free tensor sum_i w_i w_{k*,i} v_i v_i^T. It is discontinuous where k* flips, which is
///    why Sample is the default.

#include <array>
#include <cstdint>
#include <span>
#include <optional>
#include <string_view>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/mesh/data_array.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/orientation/eigen_method.h"
#include "vrf/orientation/eigen_sample.h"
#include "vrf/orientation/orientation_state.h"
#include "vrf/orientation/tensor_method.h"

namespace vrf::orientation {

/// Which orientation model.
enum class Method { Tensor, Eigen };
/// Where the model is evaluated.
enum class Placement { Node, Sample };
/// Which eigen solver (the closed form is faster; GSL is the reference).
enum class EigenSolver { ClosedForm, Gsl };

/// Everything that decides the orientation state at a point.
struct OrientationConfig {
  Method method = Method::Tensor;
  Placement placement = Placement::Sample;
  EigenSolver solver = EigenSolver::ClosedForm;
  TensorParams tensor;
  EigenParams eigen;
};

/// State at a point with gradient `j` and velocity `u` (u is used by the tensor method only). The
/// closed-form eigen state is eigenSampleState(), the analysis reduced to what a state needs.
inline OrientationState pointState(const OrientationConfig& c, const Mat3d& j, const Vec3d& u) {
  if (c.method == Method::Tensor) return tensorState(j, u, c.tensor);
  if (c.solver == EigenSolver::Gsl) return eigenState(analyzeGsl(j), c.eigen);
  return eigenSampleState(j, c.eigen);
}

/// Data scales the default parameters are relative to.
struct ReferenceScales {
  double uMax = 0.0;  ///< max |u| (tensor eps_u reference).
  double nMax = 0.0;  ///< max |n| of the tensor method (s0 reference).
  double sMax = 0.0;  ///< max |J_dev|_F (eigen eps_J reference).
};

/// Measures the scales over all nodes, or over the nodes n with nodeMask[n] != 0 when a mask is
/// given (a rank of a distributed run measures only the nodes whose gradient it knows exactly;
/// the maxima of all ranks then give the serial scales). `velocity` may be null (then
/// uMax = nMax = 0).
ReferenceScales measureScales(const mesh::DataArray& gradient, const mesh::DataArray* velocity,
                              std::span<const std::uint8_t> nodeMask = {});

/// User-set values that replace the data-derived defaults.
struct ScaleOverrides {
  std::optional<double> uRef;  ///< Tensor U_ref (default uMax).
  std::optional<double> s0;    ///< Tensor s0 (default kDefaultS0Fraction * nMax).
  std::optional<double> sRef;  ///< Eigen S_ref (default sMax).
};

/// `config` with its reference scales filled from the data unless overridden.
OrientationConfig calibrate(OrientationConfig config, const ReferenceScales& scales, const ScaleOverrides& overrides = {});

/// Trilinear interpolation sum_i w_i v_i of 8 nodal matrices.
inline Mat3d interpolate(const std::array<Mat3d, 8>& v, const std::array<double, 8>& w) {
  Mat3d s = w[0] * v[0];
  for (std::size_t i = 1; i < 8; ++i) s += w[i] * v[i];
  return s;
}

/// Trilinear interpolation sum_i w_i v_i of 8 nodal vectors.
inline Vec3d interpolate(const std::array<Vec3d, 8>& v, const std::array<double, 8>& w) {
  Vec3d s = w[0] * v[0];
  for (std::size_t i = 1; i < 8; ++i) s += w[i] * v[i];
  return s;
}

/// Placement Sample: state from the 8 nodal gradients (and velocities) and the trilinear weights.
inline OrientationState sampleFromGradients(const OrientationConfig& c, const std::array<Mat3d, 8>& j,
                                            const std::array<Vec3d, 8>& u, const std::array<double, 8>& w) {
  return pointState(c, interpolate(j, w), c.method == Method::Tensor ? interpolate(u, w) : Vec3d::Zero());
}

/// Placement Node: the dominant pure state of the 8 nodal states (see the file comment).
OrientationState sampleFromNodeStates(const std::array<OrientationState, 8>& nodes, const std::array<double, 8>& w);

/// Per-node states of a whole mesh (compact, float), as computed for placement Node and written out.
struct NodeStates {
  std::vector<std::uint8_t> flakeCase;  ///< FlakeCase per node.
  std::vector<Vec3f> normal;            ///< Zero where none.
  std::vector<Vec3f> axis;              ///< Zero where none.
  std::vector<std::array<float, 3>> weights;  ///< wOriented, wTumbling, wIso.

  std::size_t size() const { return flakeCase.size(); }
  /// The state of node `n` in double precision.
  OrientationState state(std::size_t n) const;
};

/// Evaluates the (calibrated) model at every node. Parallel, deterministic.
NodeStates computeNodeStates(const OrientationConfig& config, const mesh::DataArray& gradient,
                             const mesh::DataArray* velocity);

/// Point-array names of the node states.
inline constexpr std::string_view kNormalName = "vrf_normal";
inline constexpr std::string_view kAxisName = "vrf_axis";
inline constexpr std::string_view kCaseName = "vrf_case";
inline constexpr std::string_view kWeightsName = "vrf_weights";

/// The node states as point arrays: vrf_normal (3), vrf_axis (3), vrf_case (1: 0 iso, 1, 2, 3),
/// vrf_weights (3: oriented, tumbling, iso).
std::vector<mesh::DataArray> toPointArrays(const NodeStates& states);

/// The renderer's view of the model over one mesh: cheap to query per sample, no virtual calls.
/// Holds references to the mesh arrays (which must outlive it) and, for placement Node, the node
/// states it computed at construction.
class OrientationField {
 public:
  /// `gradient`: 9-component nodal J; `velocity`: 3-component nodal u (required by the tensor
  /// method, may be null for the eigen method). `config` should be calibrated.
  OrientationField(const mesh::DataArray& gradient, const mesh::DataArray* velocity, const OrientationConfig& config);

  /// State at the point of cell `cell` with trilinear node weights `w` (VTK_HEXAHEDRON order).
  OrientationState evaluate(const mesh::Hex& cell, const std::array<double, 8>& w) const;

  const OrientationConfig& config() const { return config_; }

 private:
  const mesh::DataArray* gradient_;
  const mesh::DataArray* velocity_;
  OrientationConfig config_;
  NodeStates nodes_;
};

}  // namespace vrf::orientation
