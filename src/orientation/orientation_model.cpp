#include "vrf/orientation/orientation_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/field/gradient.h"

namespace vrf::orientation {
namespace {

constexpr std::size_t kGrain = 1u << 13;

Vec3f toFloat(const Vec3d& v) { return v.cast<float>(); }

void checkInputs(const mesh::DataArray& gradient, const mesh::DataArray* velocity) {
  if (gradient.components != 9) throw InternalError("orientation: the gradient array must have 9 components");
  if (velocity && (velocity->components != 3 || velocity->tuples() != gradient.tuples()))
    throw InternalError("orientation: the velocity array must have 3 components and one tuple per node");
}

}  // namespace

ReferenceScales measureScales(const mesh::DataArray& gradient, const mesh::DataArray* velocity,
                              std::span<const std::uint8_t> nodeMask) {
  checkInputs(gradient, velocity);
  const std::size_t nodes = gradient.tuples();
  if (!nodeMask.empty() && nodeMask.size() != nodes)
    throw InternalError("measureScales: node mask of " + std::to_string(nodeMask.size()) + " entries for " +
                        std::to_string(nodes) + " nodes");
  const std::size_t chunks = (nodes + kGrain - 1) / kGrain;
  std::vector<ReferenceScales> partial(chunks);
  parallelForChunks(nodes, kGrain, [&](std::size_t begin, std::size_t end) {
    // Maxima of squared norms, rooted once per chunk: the root is monotonic, so these are the
    // same numbers as the maxima of the norms (Eigen's norm() is the root of squaredNorm()).
    ReferenceScales s;
    for (std::size_t n = begin; n < end; ++n) {
      if (!nodeMask.empty() && nodeMask[n] == 0) continue;
      const Mat3d j = field::gradientAt(gradient, n);
      Mat3d dev = j;
      dev.diagonal().array() -= j.trace() / 3.0;
      s.sMax = std::max(s.sMax, dev.squaredNorm());
      if (velocity) {
        const Vec3d u = field::vectorAt(*velocity, n);
        s.uMax = std::max(s.uMax, u.squaredNorm());
        s.nMax = std::max(s.nMax, tensorNormal(j, u).squaredNorm());
      }
    }
    s.uMax = std::sqrt(s.uMax);
    s.nMax = std::sqrt(s.nMax);
    s.sMax = std::sqrt(s.sMax);
    partial[begin / kGrain] = s;
  });
  ReferenceScales total;
  for (const ReferenceScales& s : partial) {
    total.uMax = std::max(total.uMax, s.uMax);
    total.nMax = std::max(total.nMax, s.nMax);
    total.sMax = std::max(total.sMax, s.sMax);
  }
  return total;
}

OrientationConfig calibrate(OrientationConfig config, const ReferenceScales& scales, const ScaleOverrides& overrides) {
  config.tensor.uRef = overrides.uRef.value_or(scales.uMax);
  config.tensor.s0 = overrides.s0.value_or(kDefaultS0Fraction * scales.nMax);
  config.eigen.sRef = overrides.sRef.value_or(scales.sMax);
  return config;
}

OrientationState sampleFromNodeStates(const std::array<OrientationState, 8>& nodes, const std::array<double, 8>& w) {
  std::array<double, 3> kind{0.0, 0.0, 0.0};  // oriented, tumbling, iso
  for (std::size_t i = 0; i < 8; ++i) {
    kind[0] += w[i] * nodes[i].wOriented;
    kind[1] += w[i] * nodes[i].wTumbling;
    kind[2] += w[i] * nodes[i].wIso;
  }
  const auto dominant = static_cast<std::size_t>(std::max_element(kind.begin(), kind.end()) - kind.begin());
  if (dominant == 2) return OrientationState::iso();
  Mat3d tensor = Mat3d::Zero();
  std::size_t strongest = 0;
  double strongestWeight = -1.0;
  for (std::size_t i = 0; i < 8; ++i) {
    const double k = w[i] * (dominant == 0 ? nodes[i].wOriented : nodes[i].wTumbling);
    const Vec3d& v = dominant == 0 ? nodes[i].normal : nodes[i].axis;
    tensor += k * v * v.transpose();  // sign-free: v and -v give the same tensor
    if (k > strongestWeight) {
      strongestWeight = k;
      strongest = i;
    }
  }
  Eigen::SelfAdjointEigenSolver<Mat3d> solver;
  solver.computeDirect(tensor);
  const Vec3d v = canonicalSign(solver.eigenvectors().col(2).normalized());
  const FlakeCase flakeCase = nodes[strongest].flakeCase;
  if (dominant == 0) return OrientationState::oriented(v, 1.0, flakeCase);
  return OrientationState::tumbling(v, Vec3d::Zero(), 1.0, flakeCase);
}

OrientationState NodeStates::state(std::size_t n) const {
  OrientationState s;
  s.flakeCase = static_cast<FlakeCase>(flakeCase[n]);
  s.normal = normal[n].cast<double>();
  s.axis = axis[n].cast<double>();
  s.wOriented = static_cast<double>(weights[n][0]);
  s.wTumbling = static_cast<double>(weights[n][1]);
  s.wIso = static_cast<double>(weights[n][2]);
  return s;
}

NodeStates computeNodeStates(const OrientationConfig& config, const mesh::DataArray& gradient,
                             const mesh::DataArray* velocity) {
  checkInputs(gradient, velocity);
  if (config.method == Method::Tensor && !velocity)
    throw InternalError("orientation: the tensor method needs the velocity");
  const std::size_t nodes = gradient.tuples();
  NodeStates out;
  out.flakeCase.assign(nodes, 0);
  out.normal.assign(nodes, Vec3f::Zero());
  out.axis.assign(nodes, Vec3f::Zero());
  out.weights.assign(nodes, {0.0f, 0.0f, 1.0f});
  parallelForChunks(nodes, kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t n = begin; n < end; ++n) {
      const Vec3d u = velocity ? field::vectorAt(*velocity, n) : Vec3d::Zero();
      const OrientationState s = pointState(config, field::gradientAt(gradient, n), u);
      out.flakeCase[n] = static_cast<std::uint8_t>(s.flakeCase);
      out.normal[n] = toFloat(s.normal);  // also in case 3 (left eigenvector of lambda_r, weight 1 - w3)
      out.axis[n] = toFloat(s.axis);
      out.weights[n] = {static_cast<float>(s.wOriented), static_cast<float>(s.wTumbling), static_cast<float>(s.wIso)};
    }
  });
  return out;
}

std::vector<mesh::DataArray> toPointArrays(const NodeStates& states) {
  const std::size_t nodes = states.size();
  const auto make = [nodes](std::string_view name, int components, ScalarType type) {
    mesh::DataArray a;
    a.name = std::string(name);
    a.components = components;
    a.sourceType = type;
    // assign, not resize: GCC 12 at -O3 reports a false null dereference in resize() here.
    a.values.assign(nodes * static_cast<std::size_t>(components), 0.0f);
    return a;
  };
  mesh::DataArray normal = make(kNormalName, 3, ScalarType::Float32);
  mesh::DataArray axis = make(kAxisName, 3, ScalarType::Float32);
  mesh::DataArray flakeCase = make(kCaseName, 1, ScalarType::UInt8);
  mesh::DataArray weights = make(kWeightsName, 3, ScalarType::Float32);
  for (std::size_t n = 0; n < nodes; ++n) {
    for (std::size_t k = 0; k < 3; ++k) {
      normal.values[n * 3 + k] = states.normal[n][static_cast<Eigen::Index>(k)];
      axis.values[n * 3 + k] = states.axis[n][static_cast<Eigen::Index>(k)];
      weights.values[n * 3 + k] = states.weights[n][k];
    }
    flakeCase.values[n] = static_cast<float>(states.flakeCase[n]);
  }
  std::vector<mesh::DataArray> out;
  out.push_back(std::move(normal));
  out.push_back(std::move(axis));
  out.push_back(std::move(flakeCase));
  out.push_back(std::move(weights));
  return out;
}

OrientationField::OrientationField(const mesh::DataArray& gradient, const mesh::DataArray* velocity,
                                   const OrientationConfig& config)
    : gradient_(&gradient), velocity_(velocity), config_(config) {
  checkInputs(gradient, velocity);
  if (config.method == Method::Tensor && !velocity)
    throw InternalError("orientation: the tensor method needs the velocity");
  if (config.placement == Placement::Node) nodes_ = computeNodeStates(config, gradient, velocity);
}

OrientationState OrientationField::evaluate(const mesh::Hex& cell, const std::array<double, 8>& w) const {
  if (config_.placement == Placement::Node) {
    std::array<OrientationState, 8> states;
    for (std::size_t i = 0; i < 8; ++i) states[i] = nodes_.state(cell[i]);
    return sampleFromNodeStates(states, w);
  }
  std::array<Mat3d, 8> j;
  std::array<Vec3d, 8> u;
  for (std::size_t i = 0; i < 8; ++i) {
    j[i] = field::gradientAt(*gradient_, cell[i]);
    u[i] = velocity_ ? field::vectorAt(*velocity_, cell[i]) : Vec3d::Zero();
  }
  return sampleFromGradients(config_, j, u, w);
}

}  // namespace vrf::orientation
