#pragma once
/// \file Evaluation of the samples inside one cell: the cell's node data gathered once per
/// interval, then per sample the inverse map (physical point -> parametric point), trilinear
/// interpolation, and the orientation state or scalar that SampleShader / the transfer function
/// turn into optics.

#include <array>
#include <cstddef>
#include <cstdint>

#include "vrf/core/types.h"
#include "vrf/field/hex_shape.h"
#include "vrf/field/inverse_trilinear.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/orientation/orientation_model.h"
#include "vrf/orientation/orientation_state.h"
#include "vrf/render/prepared_field.h"
#include "vrf/render/render_parameters.h"
#include "vrf/render/sample_optics.h"
#include "vrf/render/sample_shader.h"

namespace vrf::render {

/// Floats per node in a FlakeNodeBlock: J (9, row-major) and u (3): three 4-float vectors.
inline constexpr std::size_t kFlakeNodeFloats = 12;

/// The nodal J and u of one cell for placement Sample, in the arrays' own float precision. Laid
/// out node by node, so that interpolating all twelve values is a few vector multiply-adds of one
/// weight times one node's row.
struct alignas(64) FlakeNodeBlock {
  float value[8][kFlakeNodeFloats];
};

/// J and u at a sample: sum_i w_i (J_i, u_i), in float like the data, summed node by node.
inline void interpolateFlake(const FlakeNodeBlock& block, const std::array<double, 8>& w, Mat3d& j, Vec3d& u) {
  alignas(64) float sum[kFlakeNodeFloats] = {};
  for (std::size_t i = 0; i < 8; ++i) {
    const auto weight = static_cast<float>(w[i]);
    for (std::size_t k = 0; k < kFlakeNodeFloats; ++k) sum[k] += weight * block.value[i][k];
  }
  j << sum[0], sum[1], sum[2], sum[3], sum[4], sum[5], sum[6], sum[7], sum[8];
  u = Vec3d(sum[9], sum[10], sum[11]);
}

/// Samples one cell at a time, for one ray. load() fetches a cell's data once per interval;
/// evaluate() gives the optics at a point inside it, independently of the cell's other samples
/// (so the processor can overlap them).
class CellSampler {
 public:
  CellSampler(const PreparedField& field, const RenderParameters& parameters, const SampleShader& shader)
      : field_(field),
        parameters_(parameters),
        shader_(shader),
        flake_(parameters.model != VisualModel::Scalar),
        nodePlacement_(flake_ && field.orientation.placement == orientation::Placement::Node),
        gradientValues_(flake_ && !nodePlacement_ ? field.gradient.values.data() : nullptr),
        velocityValues_(flake_ && !nodePlacement_ && field.velocity ? field.velocity->values.data() : nullptr) {}

  /// Gathers the nodes of `hex` and the data the model samples.
  void load(const mesh::Hex& hex) {
    const mesh::HexMesh& mesh = *field_.mesh;
    for (std::size_t i = 0; i < 8; ++i) {
      const std::size_t n = hex[i];
      x_[i] = mesh.points[n].cast<double>();
      if (!flake_) {
        scalar_[i] = field_.scalar[n];
      } else if (nodePlacement_) {
        states_[i] = field_.nodeStates.state(n);
      } else {
        // Element loops, not copy_n: these short copies would otherwise become memmove calls.
        const float* g = gradientValues_ + 9 * n;
        for (std::size_t c = 0; c < 9; ++c) flakeBlock_.value[i][c] = g[c];
        const float* velocity = velocityValues_ != nullptr ? velocityValues_ + 3 * n : nullptr;
        for (std::size_t c = 0; c < 3; ++c) flakeBlock_.value[i][9 + c] = velocity != nullptr ? velocity[c] : 0.0f;
      }
    }
    map_ = field::TrilinearMap(x_);
    prepared_ = false;
  }

  /// The optics at `position` (inside the loaded cell); counts an inverse map that did not
  /// converge in `newtonFailures` (the clamped iterate is used).
  SampleOptics evaluate(const Vec3d& position, std::uint32_t& newtonFailures) {
    const std::array<double, 8> w = field::hexShape(locate(position, newtonFailures));
    SampleOptics o;
    if (!flake_) {
      double s = 0.0;
      for (std::size_t i = 0; i < 8; ++i) s += w[i] * scalar_[i];
      o.sigma = parameters_.transferFunction->extinction(s);
      o.color = parameters_.transferFunction->color(s);
    } else if (nodePlacement_) {
      o = shader_.shade(orientation::sampleFromNodeStates(states_, w));
    } else {
      Mat3d j;
      Vec3d u;
      interpolateFlake(flakeBlock_, w, j, u);
      o = shader_.shade(orientation::pointState(field_.orientation, j, u));
    }
    return o;
  }

 private:
  /// The parametric point of `position`. It starts from the cell's affine approximation around
  /// its centre and is refined by chord steps with the centre's inverse Jacobian, taken once per
  /// interval (on the first sample); full Newton takes over where the cell is too curved for that
  /// to converge. No sample's start depends on the previous sample's result.
  Vec3d locate(const Vec3d& position, std::uint32_t& newtonFailures) {
    const Vec3d centre = Vec3d::Constant(0.5);
    if (!prepared_) {
      prepared_ = true;
      haveInverse_ = map_.inverseJacobian(centre, inverse_);
      centreImage_ = map_.point(centre);
    }
    Vec3d xi = centre;
    bool located = false;
    if (haveInverse_) {
      xi = centre + inverse_ * (position - centreImage_);
      located = map_.refine(position, xi, inverse_, field::kSampleLocationTolerance) > 0;
    }
    if (!located) {
      xi = centre;
      if (map_.solve(position, xi) <= 0) ++newtonFailures;
    }
    return xi;
  }

  const PreparedField& field_;
  const RenderParameters& parameters_;
  const SampleShader& shader_;
  bool flake_;
  bool nodePlacement_;
  const float* gradientValues_;
  const float* velocityValues_;

  std::array<Vec3d, 8> x_;
  FlakeNodeBlock flakeBlock_;
  std::array<orientation::OrientationState, 8> states_;
  std::array<double, 8> scalar_{};
  field::TrilinearMap map_;
  Mat3d inverse_ = Mat3d::Zero();
  Vec3d centreImage_ = Vec3d::Zero();
  bool prepared_ = false, haveInverse_ = false;
};

}  // namespace vrf::render
