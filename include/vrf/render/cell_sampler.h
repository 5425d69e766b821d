#pragma once
/// \file Evaluation of the samples inside one cell: the cell's node data gathered once per
/// interval (in float, the data's precision), then per sample the inverse map (physical point ->
/// parametric point), trilinear interpolation, and the orientation state or scalar that
/// SampleShader / the transfer function turn into optics.

#include <array>
#include <cstddef>
#include <cstdint>

#include "vrf/core/types.h"
#include "vrf/field/float_trilinear_map.h"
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

/// The nodal J and u of one cell for placement Sample, in the arrays' own float precision, node
/// by node as three 4-float lanes: J00 J01 J02 J10 | J11 J12 J20 J21 | J22 u0 u1 u2. Interpolating
/// all twelve values is then 24 vector multiply-adds of one weight times one node's lanes.
struct FlakeNodeBlock {
  field::Lane4f value[8][3];
};

/// J and u at a sample: sum_i w_i (J_i, u_i) in float like the data, summed node by node; `out`
/// receives the twelve sums in the order of FlakeNodeBlock.
inline void interpolateFlake(const FlakeNodeBlock& block, const std::array<float, 8>& w, float (&out)[12]) {
  field::Lane4f sum0 = block.value[0][0] * w[0], sum1 = block.value[0][1] * w[0], sum2 = block.value[0][2] * w[0];
  for (std::size_t i = 1; i < 8; ++i) {
    sum0 += block.value[i][0] * w[i];
    sum1 += block.value[i][1] * w[i];
    sum2 += block.value[i][2] * w[i];
  }
  Eigen::Map<field::Lane4f> first(&out[0]), second(&out[4]), third(&out[8]);
  first = sum0;
  second = sum1;
  third = sum2;
}

/// Trilinear weights N_i(xi) in float (field::hexShape's products in the same order).
inline std::array<float, 8> hexShapeFloat(const field::Lane4f& xi) {
  const float r1 = xi[0], s1 = xi[1], t1 = xi[2];
  const float r0 = 1.0f - r1, s0 = 1.0f - s1, t0 = 1.0f - t1;
  const float rs00 = r0 * s0, rs10 = r1 * s0, rs11 = r1 * s1, rs01 = r0 * s1;
  return {rs00 * t0, rs10 * t0, rs11 * t0, rs01 * t0, rs00 * t1, rs10 * t1, rs11 * t1, rs01 * t1};
}

/// Counts of the sample path's decisions, for tests and profiles.
struct SamplerCounters {
  std::uint64_t anchors = 0;          ///< Intervals whose anchor the float map solved.
  std::uint64_t anchorFailures = 0;   ///< Intervals left to the double path (float anchor failed).
  std::uint64_t floatSamples = 0;     ///< Samples located by the float path.
  std::uint64_t doubleSamples = 0;    ///< Samples located by the double map (fallback).
  std::uint64_t chordSteps = 0;       ///< Float chord steps over all float samples.
};

/// Samples one cell at a time, for one ray. load() fetches a cell's data once per interval and
/// solves the inverse map once, at the interval's midpoint; evaluate() gives the optics at a
/// lattice point of the interval, independently of the cell's other samples.
///
/// Locating a sample (the float path, field/float_trilinear_map.h): along the ray's chord through
/// the cell the parametric point moves smoothly, xi(t) = xi_m + (t - t_m) xi' + (t - t_m)^2 xi''/2
/// + O((t - t_m)^3) with xi' = (dx/dxi)^-1 d at the midpoint and xi'' from the map's mixed second
/// derivatives (FloatTrilinearMap::halfCurvature). So each sample starts from that parabola and
/// needs one chord step with the midpoint's inverse Jacobian (more only in curved cells) to meet
/// kFloatSampleLocationTolerance; a step that fails to halve its predecessor hands the sample to
/// the double map (affine start, chord, then full Newton, counting Newton's failures as before).
class CellSampler {
 public:
  /// `origin`, `direction`: the camera ray, sample positions are origin + t direction.
  CellSampler(const PreparedField& field, const RenderParameters& parameters, const SampleShader& shader,
              const Vec3d& origin, const Vec3d& direction)
      : field_(field),
        parameters_(parameters),
        shader_(shader),
        origin_(origin),
        direction_(direction),
        directionLanes_(static_cast<float>(direction.x()), static_cast<float>(direction.y()),
                        static_cast<float>(direction.z()), 0.0f),
        flake_(parameters.model != VisualModel::Scalar),
        nodePlacement_(flake_ && field.orientation.placement == orientation::Placement::Node),
        tensor_(flake_ && field.orientation.method == orientation::Method::Tensor),
        gradientValues_(flake_ && !nodePlacement_ ? field.gradient.values.data() : nullptr),
        velocityValues_(flake_ && !nodePlacement_ && field.velocity ? field.velocity->values.data() : nullptr) {}

  /// Gathers the nodes of `hex` and the data the model samples, for the interval [tIn, tOut] of
  /// the ray, and locates the interval's midpoint.
  void load(const mesh::Hex& hex, double tIn, double tOut) {
    const mesh::HexMesh& mesh = *field_.mesh;
    hex_ = &hex;
    const Vec3f& first = mesh.points[hex[0]];
    std::array<field::Lane4f, 8> local;
    // A float difference is the correctly rounded exact difference: 6e-8 of the cell's size.
    for (std::size_t i = 0; i < 8; ++i) {
      const Vec3f& x = mesh.points[hex[i]];
      local[i] = field::Lane4f(x.x() - first.x(), x.y() - first.y(), x.z() - first.z(), 0.0f);
    }
    // One loop per model, so that the node loops carry no branches.
    if (!flake_) {
      for (std::size_t i = 0; i < 8; ++i) scalar_[i] = field_.scalar[hex[i]];
    } else if (nodePlacement_) {
      for (std::size_t i = 0; i < 8; ++i) states_[i] = field_.nodeStates.state(hex[i]);
    } else {
      for (std::size_t i = 0; i < 8; ++i) {
        const float* g = gradientValues_ + 9 * std::size_t{hex[i]};
        flakeBlock_.value[i][0] = Eigen::Map<const field::Lane4f>(g);
        flakeBlock_.value[i][1] = Eigen::Map<const field::Lane4f>(g + 4);
        flakeBlock_.value[i][2] = field::Lane4f(g[8], 0.0f, 0.0f, 0.0f);
      }
      if (velocityValues_ != nullptr)
        for (std::size_t i = 0; i < 8; ++i) {
          const float* velocity = velocityValues_ + 3 * std::size_t{hex[i]};
          flakeBlock_.value[i][2].tail<3>() = Eigen::Map<const Eigen::Array3f>(velocity);
        }
    }
    floatMap_.assign(local);
    doubleMapReady_ = false;
    prepared_ = false;

    tMid_ = 0.5 * (tIn + tOut);
    const Vec3d mid = origin_ + tMid_ * direction_ - first.cast<double>();
    midPoint_ = field::Lane4f(static_cast<float>(mid.x()), static_cast<float>(mid.y()), static_cast<float>(mid.z()), 0.0f);
    anchor_ = field::Lane4f(0.5f, 0.5f, 0.5f, 0.0f);
    // The anchor is solved more tightly than a sample needs, so that a sample's start carries
    // only the chord's curvature and one step brings it within the tolerance.
    anchored_ = floatMap_.solve(midPoint_, anchor_, midInverse_, 0.125f * field::kFloatSampleLocationTolerance) > 0;
    if (anchored_) {
      tangent_ = midInverse_.apply(directionLanes_);
      curvature_ = floatMap_.halfCurvature(anchor_, tangent_, midInverse_);
      ++counters_.anchors;
    } else {
      ++counters_.anchorFailures;
    }
  }

  /// The optics at the lattice point `t` of the loaded interval; counts an inverse map that did
  /// not converge in `newtonFailures` (the clamped iterate is used).
  SampleOptics evaluate(double t, std::uint32_t& newtonFailures) {
    const std::array<float, 8> w = hexShapeFloat(locate(t, newtonFailures));
    SampleOptics o;
    if (!flake_) {
      float s = 0.0f;
      for (std::size_t i = 0; i < 8; ++i) s += w[i] * scalar_[i];
      o.sigma = parameters_.transferFunction->extinction(s);
      o.color = parameters_.transferFunction->color(s);
    } else if (nodePlacement_) {
      std::array<double, 8> weights;
      for (std::size_t i = 0; i < 8; ++i) weights[i] = w[i];
      o = shader_.shade(orientation::sampleFromNodeStates(states_, weights));
    } else {
      alignas(16) float sums[12];
      interpolateFlake(flakeBlock_, w, sums);
      if (tensor_) {
        o = shader_.shade(orientation::tensorStateFromFloats(sums, sums + 9, field_.orientation.tensor));
      } else {
        Mat3d j;
        j << sums[0], sums[1], sums[2], sums[3], sums[4], sums[5], sums[6], sums[7], sums[8];
        o = shader_.shade(orientation::pointState(field_.orientation, j, Vec3d(sums[9], sums[10], sums[11])));
      }
    }
    return o;
  }

  const SamplerCounters& counters() const { return counters_; }

 private:
  /// The parametric point of the lattice point `t`: the float path from the interval's anchor,
  /// else the double map.
  field::Lane4f locate(double t, std::uint32_t& newtonFailures) {
    if (anchored_) {
      const auto dt = static_cast<float>(t - tMid_);
      const field::Lane4f p = midPoint_ + directionLanes_ * dt;
      field::Lane4f xi = anchor_ + (tangent_ + curvature_ * dt) * dt;
      const int steps = floatMap_.refine(p, xi, midInverse_, field::kFloatSampleLocationTolerance);
      if (steps > 0) {
        ++counters_.floatSamples;
        counters_.chordSteps += static_cast<std::uint64_t>(steps);
        return xi;
      }
    }
    ++counters_.doubleSamples;
    const Vec3d xi = locateDouble(origin_ + t * direction_, newtonFailures);
    return field::Lane4f(static_cast<float>(xi.x()), static_cast<float>(xi.y()), static_cast<float>(xi.z()), 0.0f);
  }

  /// The double path: the cell's affine approximation around its centre refined by chord steps
  /// with the centre's inverse Jacobian to kSampleLocationTolerance, full Newton where the cell
  /// is too curved for that to converge.
  Vec3d locateDouble(const Vec3d& position, std::uint32_t& newtonFailures) {
    const Vec3d centre = Vec3d::Constant(0.5);
    if (!doubleMapReady_) {
      doubleMapReady_ = true;
      std::array<Vec3d, 8> x;
      for (std::size_t i = 0; i < 8; ++i) x[i] = field_.mesh->points[(*hex_)[i]].cast<double>();
      map_ = field::TrilinearMap(x);
    }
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
  Vec3d origin_, direction_;
  field::Lane4f directionLanes_;
  bool flake_;
  bool nodePlacement_;
  bool tensor_;
  const float* gradientValues_;
  const float* velocityValues_;

  const mesh::Hex* hex_ = nullptr;
  FlakeNodeBlock flakeBlock_;
  std::array<orientation::OrientationState, 8> states_;
  std::array<float, 8> scalar_{};

  // Float path: the map relative to node 0, the interval's midpoint and its parametric anchor.
  field::FloatTrilinearMap floatMap_;
  double tMid_ = 0.0;
  field::Lane4f midPoint_ = field::Lane4f::Zero(), anchor_ = field::Lane4f::Zero(), tangent_ = field::Lane4f::Zero(),
                curvature_ = field::Lane4f::Zero();
  field::Columns3f midInverse_;
  bool anchored_ = false;

  // Double path, built only when a sample needs it.
  field::TrilinearMap map_;
  Mat3d inverse_ = Mat3d::Zero();
  Vec3d centreImage_ = Vec3d::Zero();
  bool doubleMapReady_ = false, prepared_ = false, haveInverse_ = false;

  SamplerCounters counters_;
};

}  // namespace vrf::render
