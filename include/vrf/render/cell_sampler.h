#pragma once
/// \file Evaluation of the samples inside one cell: the cell's node data gathered once per
/// interval (in float, the data's precision), then per sample the inverse map (physical point ->
/// parametric point), trilinear interpolation, and the orientation state or scalar that
/// SampleShader / the transfer function turn into optics.

#include <array>
#include <cstddef>
#include <cstdint>

#include "vrf/accel/ray.h"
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
  std::uint64_t chainedEntries = 0;   ///< Intervals whose entry came from the previous cell's exit.
};

/// The parametric corners of a hex in VTK_HEXAHEDRON node order (r, s, t, 0).
inline const std::array<field::Lane4f, 8>& hexCornerParameters() {
  static const std::array<field::Lane4f, 8> corners{
      field::Lane4f(0, 0, 0, 0), field::Lane4f(1, 0, 0, 0), field::Lane4f(1, 1, 0, 0), field::Lane4f(0, 1, 0, 0),
      field::Lane4f(0, 0, 1, 0), field::Lane4f(1, 0, 1, 0), field::Lane4f(1, 1, 1, 0), field::Lane4f(0, 1, 1, 0)};
  return corners;
}

/// The corners of face f of a hex in VTK_HEXAHEDRON node order, counter-clockwise seen from
/// outside the cell (accel::kHexFaces). Face f (accel/face_topology.h numbering: 0 = r-, 1 = r+,
/// 2 = s-, 3 = s+, 4 = t-, 5 = t+) holds the points whose parametric coordinate f / 2 is f % 2.
inline constexpr std::array<std::array<std::uint8_t, 4>, 6> kSampledFaceCorners{
    {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}}};

/// The parametric point, in the coordinates of hex `to`, of the point `xi` on face `fromFace` of
/// hex `from`, where the two cells share that face as `toFace` of `to` (the same four nodes). A
/// shared face's bilinear map is the same in both cells, so the correspondence is the affine map
/// of the unit square that takes the corners of one onto the same nodes of the other: exact, and
/// the fixed coordinate of `toFace` comes out exactly 0 or 1. False if the corners do not match.
inline bool mapAcrossFace(const mesh::Hex& from, unsigned fromFace, const field::Lane4f& xi, const mesh::Hex& to,
                          unsigned toFace, field::Lane4f& mapped) {
  const std::array<field::Lane4f, 8>& corners = hexCornerParameters();
  const std::array<std::uint8_t, 4>& a = kSampledFaceCorners[fromFace];
  const std::array<std::uint8_t, 4>& b = kSampledFaceCorners[toFace];
  // `from`'s first corner and its two neighbours on the face, found among `to`'s face corners.
  // Seen from the other cell the face winds the other way, so the neighbours are normally the
  // previous and next corner there; the other pairing is accepted too (a mirrored cell).
  std::size_t origin = 4;
  for (std::size_t i = 0; i < 4; ++i)
    if (to[b[i]] == from[a[0]]) origin = i;
  if (origin == 4) return false;
  std::uint8_t first = b[(origin + 3) % 4], second = b[(origin + 1) % 4];
  if (to[first] != from[a[1]]) std::swap(first, second);
  if (to[first] != from[a[1]] || to[second] != from[a[3]]) return false;
  // The face's edges from its first corner are unit steps along one parametric axis each (sign
  // included), so a dot product reads off the point's coordinate along each edge.
  const field::Lane4f offset = xi - corners[a[0]];
  const float along = (offset * (corners[a[1]] - corners[a[0]])).sum();
  const float across = (offset * (corners[a[3]] - corners[a[0]])).sum();
  const field::Lane4f& start = corners[b[origin]];
  mapped = start + (corners[first] - start) * along + (corners[second] - start) * across;
  return true;
}

/// Samples one cell at a time, for one ray. load() fetches a cell's data once per interval and
/// fixes the parametric chord of the interval; evaluate() gives the optics at a lattice point of
/// the interval, independently of the cell's other samples.
///
/// Locating a sample (the float path, field/float_trilinear_map.h): along the ray's chord through
/// the cell the parametric point moves smoothly, xi(t) = q(t) + O(L^3) for a parabola q with the
/// map's second derivative along the ray (FloatTrilinearMap::halfCurvature). Where the ray comes
/// from the previous loaded cell through a shared face (the usual case of the face walk), the
/// entry's parametric point is the previous exit mapped across the face (mapAcrossFace, exact),
/// the exit is one Taylor step from it refined by float chord steps with the entry's inverse
/// Jacobian, and q passes through both ends. Elsewhere (a stretch's first cell, a cell after one
/// without samples) q is the Taylor parabola at the interval's midpoint, solved by float Newton as
/// before. Each sample starts on q and takes chord steps (one, more only in curved cells) to meet
/// kFloatSampleLocationTolerance; a step that fails to halve its predecessor hands the sample to
/// the double map (affine start, chord, then full Newton, counting Newton's failures as before).
/// So where a sample starts changes only how many steps it takes, never the tolerance it meets.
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

  /// Gathers the nodes of `hex` and the data the model samples, for `interval` of the ray, and
  /// fixes the chord of parametric points the interval's samples start from.
  void load(const mesh::Hex& hex, const accel::CellInterval& interval) {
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
    } else if (velocityValues_ != nullptr) {
      // Each node's third lane is built once from J22 and u (not zeroed, then overwritten).
      for (std::size_t i = 0; i < 8; ++i) {
        const float* g = gradientValues_ + 9 * std::size_t{hex[i]};
        const float* velocity = velocityValues_ + 3 * std::size_t{hex[i]};
        flakeBlock_.value[i][0] = Eigen::Map<const field::Lane4f>(g);
        flakeBlock_.value[i][1] = Eigen::Map<const field::Lane4f>(g + 4);
        flakeBlock_.value[i][2] = field::Lane4f(g[8], velocity[0], velocity[1], velocity[2]);
      }
    } else {
      for (std::size_t i = 0; i < 8; ++i) {
        const float* g = gradientValues_ + 9 * std::size_t{hex[i]};
        flakeBlock_.value[i][0] = Eigen::Map<const field::Lane4f>(g);
        flakeBlock_.value[i][1] = Eigen::Map<const field::Lane4f>(g + 4);
        flakeBlock_.value[i][2] = field::Lane4f(g[8], 0.0f, 0.0f, 0.0f);
      }
    }
    floatMap_.assign(local);
    doubleMapReady_ = false;
    prepared_ = false;

    const double tIn = interval.tIn, tOut = interval.tOut;
    const Vec3d entry = origin_ + tIn * direction_ - first.cast<double>();
    entryPoint_ = field::Lane4f(static_cast<float>(entry.x()), static_cast<float>(entry.y()),
                                static_cast<float>(entry.z()), 0.0f);
    tIn_ = tIn;
    tOut_ = tOut;
    const auto length = static_cast<float>(tOut - tIn);
    const field::Lane4f exitPoint = entryPoint_ + directionLanes_ * length;

    // Where the ray comes straight from the previous loaded cell through their shared face, the
    // entry's parametric point is that cell's exit point mapped across the face (exact); the
    // exit is then the Taylor step from the entry, refined on the ray. Samples start on the
    // parabola through both ends, so no 3-D Newton solve is needed.
    const bool chained = exitKnown_ && interval.entryFace != accel::kNoFace && tIn == exitT_ &&
                         mapAcrossFace(*previousHex_, previousExitFace_, exitXi_, hex, interval.entryFace, entryXi_);
    exitKnown_ = false;
    chord_ = false;
    if (chained && floatMap_.inverseJacobian(entryXi_, chordInverse_)) {
      const field::Lane4f tangent = chordInverse_.apply(directionLanes_);
      const field::Lane4f curvature = floatMap_.halfCurvature(entryXi_, tangent, chordInverse_);
      field::Lane4f exit = entryXi_ + (tangent + curvature * length) * length;
      if (floatMap_.refine(exitPoint, exit, chordInverse_, field::kFloatSampleLocationTolerance) > 0) {
        chord_ = true;
        ++counters_.chainedEntries;
        slope_ = (exit - entryXi_) * (1.0f / length);
        curvature_ = curvature;
        rememberExit(hex, interval, exit);
        return;
      }
    }

    // Otherwise the midpoint anchor by float Newton from the centre, solved more tightly than a
    // sample needs, so that a sample's start carries only the chord's curvature.
    tMid_ = 0.5 * (tIn + tOut);
    midPoint_ = entryPoint_ + directionLanes_ * static_cast<float>(tMid_ - tIn);
    anchor_ = field::Lane4f(0.5f, 0.5f, 0.5f, 0.0f);
    anchored_ = floatMap_.solve(midPoint_, anchor_, chordInverse_, kEndTolerance) > 0;
    if (anchored_) {
      tangent_ = chordInverse_.apply(directionLanes_);
      curvature_ = floatMap_.halfCurvature(anchor_, tangent_, chordInverse_);
      ++counters_.anchors;
      const auto half = static_cast<float>(tOut - tMid_);
      field::Lane4f exit = anchor_ + (tangent_ + curvature_ * half) * half;
      if (floatMap_.refine(exitPoint, exit, chordInverse_, kEndTolerance) > 0) rememberExit(hex, interval, exit);
    } else {
      ++counters_.anchorFailures;
    }
  }

  /// The optics at the lattice point `t` of the loaded interval; counts an inverse map that did
  /// not converge in `newtonFailures` (the clamped iterate is used).
  /// Always inlined into the caller's sample loop: called once per sample, it would otherwise
  /// pay a call, its register saves and the optics returned through memory (~25 instructions).
  [[gnu::always_inline]] SampleOptics evaluate(double t, std::uint32_t& newtonFailures) {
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
        Vec3f normal;
        double confidence = 0.0;
        o = orientation::tensorNormalFromFloats(sums, sums + 9, field_.orientation.tensor, normal, confidence)
                ? shader_.shadeOriented(normal, confidence)
                : shader_.shade(orientation::OrientationState::iso());
      } else if (field_.orientation.solver == orientation::EigenSolver::ClosedForm) {
        // The eigen state straight from the float gradient (no matrix built, no dispatch).
        o = shader_.shade(orientation::eigenSampleState(std::span<const float, 9>(sums, 9), field_.orientation.eigen));
      } else {
        Mat3d j;
        j << sums[0], sums[1], sums[2], sums[3], sums[4], sums[5], sums[6], sums[7], sums[8];
        o = shader_.shade(orientation::pointState(field_.orientation, j, Vec3d(sums[9], sums[10], sums[11])));
      }
    }
    return o;
  }

  const SamplerCounters& counters() const { return counters_; }

  /// The parametric point of the lattice point `t` of the loaded interval: the float path from
  /// the interval's chord or anchor, else the double map.
  field::Lane4f locate(double t, std::uint32_t& newtonFailures) {
    field::Lane4f xi, p;
    bool started = true;
    if (chord_) {
      const auto fromEntry = static_cast<float>(t - tIn_), toExit = static_cast<float>(t - tOut_);
      p = entryPoint_ + directionLanes_ * fromEntry;
      xi = entryXi_ + slope_ * fromEntry + curvature_ * (fromEntry * toExit);
    } else if (anchored_) {
      const auto dt = static_cast<float>(t - tMid_);
      p = midPoint_ + directionLanes_ * dt;
      xi = anchor_ + (tangent_ + curvature_ * dt) * dt;
    } else {
      started = false;
    }
    if (started) {
      const int steps = floatMap_.refine(p, xi, chordInverse_, field::kFloatSampleLocationTolerance);
      if (steps > 0) {
        ++counters_.floatSamples;
        counters_.chordSteps += static_cast<std::uint64_t>(steps);
        return xi;
      }
    }
    ++counters_.doubleSamples;
    const Vec3d located = locateDouble(origin_ + t * direction_, newtonFailures);
    return field::Lane4f(static_cast<float>(located.x()), static_cast<float>(located.y()), static_cast<float>(located.z()), 0.0f);
  }

 private:
  /// Keeps the exit's parametric point, on the exit face, for the next interval.
  void rememberExit(const mesh::Hex& hex, const accel::CellInterval& interval, field::Lane4f exit) {
    if (interval.exitFace == accel::kNoFace) return;
    // The exit lies on the face's triangles, within the float map's noise and the face's
    // bending of the bilinear face: put it on the face itself, as the next cell's entry is.
    exit[interval.exitFace / 2] = static_cast<float>(interval.exitFace % 2);
    exitXi_ = exit;
    exitT_ = interval.tOut;
    previousHex_ = &hex;
    previousExitFace_ = interval.exitFace;
    exitKnown_ = true;
  }

  /// The ends of a chord are located more tightly than a sample needs, so that a sample's start
  /// carries only the chord's curvature and one step brings it within the tolerance.
  static constexpr float kEndTolerance = 0.125f * field::kFloatSampleLocationTolerance;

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

  // Float path: the map relative to node 0, the interval's entry point; either the chord from the
  // entry's parametric point (slope per unit t, half the second derivative) or the midpoint's
  // anchor and tangent; the inverse Jacobian the chord steps use.
  field::FloatTrilinearMap floatMap_;
  double tIn_ = 0.0, tOut_ = 0.0, tMid_ = 0.0;
  field::Lane4f entryPoint_ = field::Lane4f::Zero(), entryXi_ = field::Lane4f::Zero(), slope_ = field::Lane4f::Zero();
  field::Lane4f midPoint_ = field::Lane4f::Zero(), anchor_ = field::Lane4f::Zero(), tangent_ = field::Lane4f::Zero(),
                curvature_ = field::Lane4f::Zero();
  field::Columns3f chordInverse_;
  bool chord_ = false, anchored_ = false;

  // The last loaded interval's exit, for the next interval's entry.
  const mesh::Hex* previousHex_ = nullptr;
  std::uint8_t previousExitFace_ = accel::kNoFace;
  field::Lane4f exitXi_ = field::Lane4f::Zero();
  double exitT_ = 0.0;
  bool exitKnown_ = false;

  // Double path, built only when a sample needs it.
  field::TrilinearMap map_;
  Mat3d inverse_ = Mat3d::Zero();
  Vec3d centreImage_ = Vec3d::Zero();
  bool doubleMapReady_ = false, prepared_ = false, haveInverse_ = false;

  SamplerCounters counters_;
};

}  // namespace vrf::render
