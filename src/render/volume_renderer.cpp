#include "vrf/render/volume_renderer.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/field/gradient.h"
#include "vrf/field/hex_shape.h"
#include "vrf/mesh/cell_statistics.h"
#include "vrf/parallel/collective_failure.h"
#include "vrf/render/inverse_trilinear.h"

namespace vrf::render {
namespace {

using orientation::OrientationState;

/// Two interval ends closer than this (relative to the larger |t|, at least 1) are one point:
/// the traversal guarantees contiguity to ~1e-9, so consecutive cells form one stretch.
constexpr double kContiguityTolerance = 1e-7;

/// The scalar of scalar mode at every node: a component, or the magnitude, of a point array.
void extractScalar(const mesh::HexMesh& mesh, const SceneDesc& scene, const std::string& source,
                   const DistributedFieldContext* context, PreparedField& out) {
  const TransferFunctionSettings& tf = scene.transferFunction;
  const mesh::DataArray* array = nullptr;
  if (tf.array.empty()) {
    field::GradientOptions options;
    options.source = source;
    options.velocityArray = scene.input.velocityArray;
    array = &field::findVelocity(mesh, options);
    out.scalarName = "speed";
  } else {
    array = mesh.pointData.find(tf.array);
    if (array == nullptr) throwInputError(source, "transfer_function.array", "no point array named '" + tf.array + "'");
    out.scalarName = tf.array;
  }
  if (tf.component >= array->components)
    throwInputError(source, "transfer_function.component",
                    "array '" + array->name + "' has " + std::to_string(array->components) + " components");
  const auto comps = static_cast<std::size_t>(array->components);
  out.scalar.resize(array->tuples());
  for (std::size_t n = 0; n < out.scalar.size(); ++n) {
    if (tf.component >= 0 || comps == 1) {
      out.scalar[n] = array->values[n * comps + static_cast<std::size_t>(std::max(tf.component, 0))];
    } else {
      double s = 0.0;
      for (std::size_t c = 0; c < comps; ++c) {
        const double value = array->values[n * comps + c];
        s += value * value;
      }
      out.scalar[n] = static_cast<float>(std::sqrt(s));
    }
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t n = 0; n < out.scalar.size(); ++n) {
    const float v = out.scalar[n];
    if (context && context->trustedNodes[n] == 0) continue;
    if (std::isfinite(v)) {
      lo = std::min(lo, double(v));
      hi = std::max(hi, double(v));
    }
  }
  out.scalarMin = lo;
  out.scalarMax = hi;
}

}  // namespace

PreparedField prepareField(const mesh::HexMesh& mesh, const SceneDesc& scene, const std::string& source,
                           const DistributedFieldContext* context) {
  PreparedField out;
  out.mesh = &mesh;
  if (context) {
    if (context->trustedNodes.size() != mesh.nodeCount())
      throw InternalError("prepareField: trusted-node mask does not match the mesh");
    out.bounds = context->bounds;
    out.defaultStep = context->defaultStep;
  } else {
    const mesh::CellStatistics statistics = mesh::measureCells(mesh);
    out.bounds = mesh.bounds();
    out.defaultStep = statistics.defaultStep();
  }
  orientation::OrientationConfig config;
  config.method = scene.model == VisualModel::Eigen ? orientation::Method::Eigen : orientation::Method::Tensor;
  config.placement = scene.placement;
  config.tensor.epsU = scene.optics.epsilonU;
  config.eigen.epsJ = scene.optics.epsilonJ;
  config.eigen.tau = scene.optics.tau;
  orientation::ReferenceScales scales;

  // Local work first. A distributed run agrees on failures (a missing array fails on every rank
  // alike) before the reductions, so the message is printed once and no rank waits forever.
  std::exception_ptr failure;
  try {
    if (scene.model == VisualModel::Scalar) {
      extractScalar(mesh, scene, source, context, out);
    } else {
      field::GradientOptions options;
      options.source = source;
      options.velocityArray = scene.input.velocityArray;
      options.gradientArray = scene.input.gradientArray;
      out.velocity = &field::findVelocity(mesh, options);
      out.gradient = field::computeVelocityGradient(mesh, options).gradient;
      scales = orientation::measureScales(out.gradient, out.velocity,
                                          context ? context->trustedNodes : std::span<const std::uint8_t>{});
    }
  } catch (...) {
    if (!context) throw;
    failure = std::current_exception();
  }
  if (context) parallel::agreeOnFailure(*context->communicator, failure);

  if (scene.model == VisualModel::Scalar) {
    double lo = out.scalarMin, hi = out.scalarMax;
    if (context) {
      lo = context->communicator->allreduce(lo, parallel::ReduceOp::Min);
      hi = context->communicator->allreduce(hi, parallel::ReduceOp::Max);
    }
    out.scalarMin = lo <= hi ? lo : 0.0;
    out.scalarMax = lo <= hi ? hi : 1.0;
    return out;
  }
  if (context) {
    // Maxima over the trusted nodes of all ranks: exactly the one-process scales.
    std::array<double, 3> maxima{scales.uMax, scales.nMax, scales.sMax};
    context->communicator->allreduce(maxima, parallel::ReduceOp::Max);
    scales.uMax = maxima[0];
    scales.nMax = maxima[1];
    scales.sMax = maxima[2];
  }
  orientation::ScaleOverrides overrides;
  if (scene.optics.alignmentShear >= 0.0) overrides.s0 = scene.optics.alignmentShear;
  out.orientation = orientation::calibrate(config, scales, overrides);
  if (config.placement == orientation::Placement::Node)
    out.nodeStates = orientation::computeNodeStates(out.orientation, out.gradient, out.velocity);
  return out;
}

double defaultStep(const mesh::HexMesh& mesh) { return mesh::measureCells(mesh).defaultStep(); }

RenderParameters resolveParameters(const SceneDesc& scene, const PreparedField& field) {
  RenderParameters p;
  p.model = scene.model;
  p.preset = scene.preset;
  p.step = scene.sampling.step > 0.0 ? scene.sampling.step : field.defaultStep;
  const Bounds3f& bounds = field.bounds;
  const Vec3d extent = bounds.empty() ? Vec3d::Ones() : Vec3d((bounds.upper - bounds.lower).cast<double>());
  // Default: optical depth 10 across an eighth of the thinnest extent, the "turbid Kalliroscope"
  // look of vrf-model.md §3.3 (sigma0·d = 10 for a Taylor–Couette gap d of 1/8 of the height).
  const double thinnest = std::max(extent.minCoeff(), 1e-30);
  p.sigma0 = scene.optics.sigma0 > 0.0 ? scene.optics.sigma0 : 80.0 / thinnest;
  p.earlyTermination = scene.sampling.earlyTermination;
  p.light = scene.light.kind;
  p.lightDirection = scene.light.direction;
  p.lightIntensity = scene.light.intensity;
  p.albedo = Vec3d(scene.optics.albedo[0], scene.optics.albedo[1], scene.optics.albedo[2]);
  p.ambient = scene.optics.ambient;
  p.diffuse = scene.optics.diffuse;
  p.specular = scene.optics.specular;
  p.lobe = orientation::GlossyLobe(scene.optics.shininess);
  p.eigenDirection = scene.optics.eigenDirection == EigenDirection::Light ? orientation::ReferenceDirection::Light
                                                                          : orientation::ReferenceDirection::Half;
  p.background = Vec3d(scene.optics.background[0], scene.optics.background[1], scene.optics.background[2]);
  p.depthChannel = scene.image.depthChannel;
  p.depthThreshold = scene.image.depthThreshold;
  p.sampleCountChannel = scene.image.sampleCountChannel;
  if (scene.model == VisualModel::Scalar) {
    const TransferFunctionSettings& tf = scene.transferFunction;
    const double unit = tf.unitDistance > 0.0 ? tf.unitDistance : 2.0 * field.defaultStep;
    auto colors = tf.colors;
    auto opacities = tf.opacities;
    if (colors.empty()) colors = {{field.scalarMin, 0, 0, 0}, {field.scalarMax, 1, 1, 1}};
    if (opacities.empty()) opacities = {{field.scalarMin, 0}, {field.scalarMax, 1}};
    p.transferFunction.emplace(colors, opacities, unit);
  }
  return p;
}

VolumeRenderer::VolumeRenderer(const PreparedField& field, const accel::CellTraversal& traversal,
                               RenderParameters parameters, std::optional<SampleRegion> region)
    : field_(field), traversal_(traversal), parameters_(std::move(parameters)), region_(region) {
  if (!(parameters_.step > 0.0)) throwInputError("scene", "sampling.step", "must be positive");
  if (region_) {
    if (!region_->decomposition || region_->block < 0 || region_->block >= region_->decomposition->blockCount())
      throw InternalError("VolumeRenderer: bad sample region");
    regionBox_ = region_->decomposition->boxes()[static_cast<std::size_t>(region_->block)];
    // Grow by a hair so that rounding in the clip never drops a sample the block owns; ownership
    // itself is decided per sample by the decomposition's own rule.
    const Vec3f extent = field_.bounds.empty() ? Vec3f::Ones() : Vec3f(field_.bounds.upper - field_.bounds.lower);
    const Vec3f hair = Vec3f::Constant(1e-5f * std::max(extent.maxCoeff(), 1e-30f));
    regionBox_.lower -= hair;
    regionBox_.upper += hair;
  }
}

namespace {

/// The parameter range [t0, t1] of the ray inside `box` (slab test); t0 > t1 when it misses.
std::pair<double, double> clipToBox(const Vec3d& origin, const Vec3d& direction, const Bounds3f& box) {
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = box.lower[axis], hi = box.upper[axis];
    if (direction[axis] == 0.0) {
      if (origin[axis] < lo || origin[axis] > hi) return {1.0, 0.0};
      continue;
    }
    double a = (lo - origin[axis]) / direction[axis], b = (hi - origin[axis]) / direction[axis];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return {t0, t1};
}

}  // namespace

namespace {

/// Optical properties of one sample: extinction (per unit length) and premultiplication-ready
/// colour; or, for the 2012 paper's preset, a per-sample opacity.
struct SampleOptics {
  double sigma = 0.0;
  Vec3d color = Vec3d::Zero();
  double paperAlpha = -1.0;  ///< >= 0: opacity of the sample itself (paper2012 preset).
};

/// Floats per node in a FlakeNodeBlock: J (9, row-major) and u (3): three 4-float vectors.
constexpr std::size_t kFlakeNodeFloats = 12;

/// The nodal J and u of one cell for placement Sample, gathered once per interval in the arrays'
/// own float precision. Laid out node by node, so that interpolating all twelve values is a few
/// vector multiply-adds of one weight times one node's row.
struct alignas(64) FlakeNodeBlock {
  float value[8][kFlakeNodeFloats];
};

/// The cell data an interval needs, fetched once per interval.
struct CellData {
  std::array<Vec3d, 8> x;
  FlakeNodeBlock flake;
  std::array<OrientationState, 8> states;
  std::array<double, 8> scalar{};
};

/// J and u at a sample: sum_i w_i (J_i, u_i), in float like the data, summed node by node.
void interpolateFlake(const FlakeNodeBlock& block, const std::array<double, 8>& w, Mat3d& j, Vec3d& u) {
  alignas(64) float sum[kFlakeNodeFloats] = {};
  for (std::size_t i = 0; i < 8; ++i) {
    const auto weight = static_cast<float>(w[i]);
    for (std::size_t k = 0; k < kFlakeNodeFloats; ++k) sum[k] += weight * block.value[i][k];
  }
  j << sum[0], sum[1], sum[2], sum[3], sum[4], sum[5], sum[6], sum[7], sum[8];
  u = Vec3d(sum[9], sum[10], sum[11]);
}

}  // namespace

RayResult VolumeRenderer::traceRay(const CameraRay& cameraRay, accel::TraversalStats& stats) const {
  const RenderParameters& p = parameters_;
  const mesh::HexMesh& mesh = *field_.mesh;
  const bool flake = p.model != VisualModel::Scalar;
  const bool nodePlacement = flake && field_.orientation.placement == orientation::Placement::Node;
  const Vec3d v = -cameraRay.direction;  // toward the eye
  const bool headlight = p.light == LightKind::Headlight;
  const Vec3d l = headlight ? v : p.lightDirection;
  // With a headlight the light and the half vector are the view direction itself: the shading
  // below then evaluates the view's response once for extinction and diffuse light.
  const Vec3d h = headlight ? v : orientation::referenceDirection(orientation::ReferenceDirection::Half, l, v);
  const bool glossyAlongLight = p.model == VisualModel::Eigen && p.eigenDirection == orientation::ReferenceDirection::Light;
  const Vec3d& glossyDirection = glossyAlongLight ? l : h;
  const double ds = p.step;
  const double inverseStep = 1.0 / ds;

  RayResult result;
  // A rank evaluates only the samples of its block: the ray's stretch inside the block's box.
  double ownedBegin = -std::numeric_limits<double>::infinity(), ownedEnd = std::numeric_limits<double>::infinity();
  if (region_) {
    std::tie(ownedBegin, ownedEnd) = clipToBox(cameraRay.origin, cameraRay.direction, regionBox_);
    if (ownedBegin > ownedEnd || ownedEnd < 0.0) return result;
  }
  const auto owned = [&](double t) {
    if (!region_) return true;
    if (t < ownedBegin || t > ownedEnd) return false;
    const Vec3f point = (cameraRay.origin + t * cameraRay.direction).cast<float>();
    return region_->decomposition->locate(point) == region_->block;
  };
  double transmittance = 1.0;  // 1 - alpha, kept separately for accuracy near opaque
  double stretchStart = -std::numeric_limits<double>::infinity();
  double lastOut = -std::numeric_limits<double>::infinity();
  bool pending = false;
  double pendingT = 0.0, pendingLower = 0.0;
  SampleOptics pendingOptics;
  bool stopped = false;

  const auto shade = [&](const OrientationState& s) {
    SampleOptics o;
    const Vec3d tint = p.albedo * p.lightIntensity;
    if (p.preset == Preset::Paper2012) {
      // Navratil et al. 2012: opacity = |n.v| per sample (eigen: from the light direction and
      // I_rot when tumbling), lit by the flake intensity. Per sample, so step-dependent by design.
      const double facing = p.model == VisualModel::Eigen ? orientation::response(s, l) : orientation::response(s, v);
      o.paperAlpha = std::clamp(facing * p.sigma0 * ds, 0.0, 1.0);
      const double intensity = p.model == VisualModel::Eigen
                                   ? orientation::flakeIntensity(s, l, v, p.eigenDirection)
                                   : p.diffuse * orientation::response(s, l) + p.specular * orientation::glossyResponse(s, h, p.lobe);
      o.color = p.albedo * p.ambient + tint * intensity;
      return o;
    }
    const double facingView = orientation::response(s, v);
    o.sigma = p.sigma0 * facingView;
    const double diffuse = p.diffuse * (headlight ? facingView : orientation::response(s, l));
    const double specular = p.specular * orientation::glossyResponse(s, glossyDirection, p.lobe);
    o.color = p.albedo * p.ambient + tint * (diffuse + specular);
    return o;
  };

  /// Composites one sample over the segment [lower, upper]; returns false once the ray is opaque.
  const auto composite = [&](const SampleOptics& o, double t, double lower, double upper) {
    const double length = std::max(0.0, upper - lower);
    const double alpha = o.paperAlpha >= 0.0 ? o.paperAlpha
                         : std::isinf(o.sigma) ? 1.0
                                               : -std::expm1(-o.sigma * length);
    result.color += transmittance * alpha * o.color;
    const double before = 1.0 - transmittance;
    transmittance *= 1.0 - alpha;
    const double after = 1.0 - transmittance;
    if (before < p.depthThreshold && after >= p.depthThreshold) result.depth = t;
    return after < p.earlyTermination;
  };

  // Sample k covers [t_k - ds/2, t_k + ds/2], except that the first and the last sample of a
  // stretch of the ray inside the mesh extend to the stretch's ends: the segments partition every
  // stretch exactly. A sample is composited once the next one exists or its stretch has ended
  // (the "pending" sample), because only then is its upper end known.
  CellData cell;
  const float* gradientValues = flake && !nodePlacement ? field_.gradient.values.data() : nullptr;
  const float* velocityValues = flake && !nodePlacement && field_.velocity ? field_.velocity->values.data() : nullptr;
  bool sampleInStretch = false;
  const auto resolvePending = [&](double upper) {
    pending = false;
    if (!composite(pendingOptics, pendingT, pendingLower, upper)) stopped = true;
    return !stopped;
  };
  auto sink = accel::makeSink([&](const accel::CellInterval& interval) {
    const double scale = std::max(1.0, std::abs(interval.tIn));
    const bool contiguous = std::isfinite(lastOut) && std::abs(interval.tIn - lastOut) <= kContiguityTolerance * scale;
    if (!contiguous) {
      if (pending && !resolvePending(lastOut)) return false;
      stretchStart = interval.tIn;
      sampleInStretch = false;
    }
    // More than a step past this rank's block nothing is left to evaluate, and no sample is
    // pending (a lattice point or a stretch end has bounded the last one): stop the ray.
    if (interval.tIn > ownedEnd + ds) return false;
    lastOut = interval.tOut;

    // First lattice point at or after tIn.
    double k = std::ceil(interval.tIn * inverseStep - 0.5);  // a guess; the loops make it exact
    while ((k + 0.5) * ds < interval.tIn) k += 1.0;
    while ((k - 0.5) * ds >= interval.tIn) k -= 1.0;
    if ((k + 0.5) * ds >= interval.tOut) return true;  // no sample in this cell

    const mesh::Hex& hex = mesh.cells[interval.cell];
    for (std::size_t i = 0; i < 8; ++i) {
      const std::size_t n = hex[i];
      cell.x[i] = mesh.points[n].cast<double>();
      if (!flake) {
        cell.scalar[i] = field_.scalar[n];
      } else if (nodePlacement) {
        cell.states[i] = field_.nodeStates.state(n);
      } else {
        // Element loops, not copy_n: these short copies would otherwise become memmove calls.
        const float* g = gradientValues + 9 * n;
        for (std::size_t c = 0; c < 9; ++c) cell.flake.value[i][c] = g[c];
        const float* velocity = velocityValues != nullptr ? velocityValues + 3 * n : nullptr;
        for (std::size_t c = 0; c < 3; ++c) cell.flake.value[i][9 + c] = velocity != nullptr ? velocity[c] : 0.0f;
      }
    }
    const TrilinearMap map(cell.x);
    // The inverse map at each sample starts from the cell's affine approximation around its
    // centre and is refined by chord steps with the centre's inverse Jacobian, taken once per
    // interval; full Newton takes over where the cell is too curved for that to converge. No
    // sample's start depends on the previous sample's result, so the samples of a cell are
    // independent chains of arithmetic the processor can overlap.
    const Vec3d centre = Vec3d::Constant(0.5);
    Mat3d inverse = Mat3d::Zero();
    Vec3d centreImage = Vec3d::Zero();
    bool prepared = false, haveInverse = false;
    const auto prepare = [&] {
      if (prepared) return;
      prepared = true;
      haveInverse = map.inverseJacobian(centre, inverse);
      centreImage = map.point(centre);
    };
    /// The sample at t on the scalar path (every model and placement).
    const auto evaluate = [&](double t) {
      prepare();
      const Vec3d position = cameraRay.origin + t * cameraRay.direction;
      Vec3d xi = centre;
      bool located = false;
      if (haveInverse) {
        xi = centre + inverse * (position - centreImage);
        located = map.refine(position, xi, inverse, kSampleLocationTolerance) > 0;
      }
      if (!located) {
        xi = centre;
        if (map.solve(position, xi) <= 0) ++result.newtonFailures;
      }
      const std::array<double, 8> w = field::hexShape(xi);
      SampleOptics o;
      if (!flake) {
        double s = 0.0;
        for (std::size_t i = 0; i < 8; ++i) s += w[i] * cell.scalar[i];
        o.sigma = p.transferFunction->extinction(s);
        o.color = p.transferFunction->color(s);
      } else if (nodePlacement) {
        o = shade(orientation::sampleFromNodeStates(cell.states, w));
      } else {
        Mat3d j;
        Vec3d u;
        interpolateFlake(cell.flake, w, j, u);
        o = shade(orientation::pointState(field_.orientation, j, u));
      }
      return o;
    };
    /// Takes the next lattice sample in ray order: composites the pending one, keeps this one.
    const auto accept = [&](double t, const SampleOptics& o) {
      ++result.samples;
      if (pending && !resolvePending(t - 0.5 * ds)) return false;
      pending = true;
      pendingT = t;
      pendingLower = sampleInStretch ? t - 0.5 * ds : stretchStart;
      pendingOptics = o;
      sampleInStretch = true;
      return true;
    };
    /// A sample another rank evaluates: it still bounds the segments of this rank's neighbouring
    /// samples, exactly as in one process.
    const auto skip = [&](double t) {
      if (pending && !resolvePending(t - 0.5 * ds)) return false;
      sampleInStretch = true;
      return true;
    };

    for (; (k + 0.5) * ds < interval.tOut; k += 1.0) {
      const double t = (k + 0.5) * ds;
      if (!(owned(t) ? accept(t, evaluate(t)) : skip(t))) return false;
    }
    return true;
  });
  accel::Ray ray;
  ray.origin = cameraRay.origin;
  ray.direction = cameraRay.direction;
  ray.tMin = 0.0;
  traversal_.intervals(ray, sink, stats);
  if (pending && !stopped) resolvePending(lastOut);
  result.alpha = 1.0 - transmittance;
  return result;
}

image::Image VolumeRenderer::render(const Camera& camera, FrameStats& stats,
                                    const std::function<void(double)>& progress) const {
  const int width = camera.width(), height = camera.height();
  std::vector<std::string> channels = image::kRgbaChannels;
  if (parameters_.depthChannel) channels.push_back("depth");
  if (parameters_.sampleCountChannel) channels.push_back("samples");
  image::Image img(width, height, channels);
  const int depthChannel = img.findChannel("depth"), samplesChannel = img.findChannel("samples");
  const int tilesX = (width + kTileSize - 1) / kTileSize, tilesY = (height + kTileSize - 1) / kTileSize;
  const auto tileCount = static_cast<std::size_t>(tilesX) * static_cast<std::size_t>(tilesY);
  std::vector<accel::TraversalStats> tileStats(tileCount);
  std::vector<std::uint64_t> tileSamples(tileCount, 0), tileFailures(tileCount, 0);
  std::atomic<std::size_t> done{0};
  const Vec3d background = parameters_.background;

  // One chunk per tile: a pixel's value depends only on its own ray, so the image is the same
  // bits whichever thread renders which tile; counters are summed per tile in tile order.
  parallelForChunks(tileCount, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t tile = begin; tile < end; ++tile) {
      const int tx = static_cast<int>(tile % static_cast<std::size_t>(tilesX));
      const int ty = static_cast<int>(tile / static_cast<std::size_t>(tilesX));
      // Counters live on this thread's stack while the tile renders: the per-tile slots are
      // neighbours in memory, and updating them per interval from several threads would make
      // the cores fight over their cache lines.
      accel::TraversalStats traversalStats;
      std::uint64_t samples = 0, failures = 0;
      for (int y = ty * kTileSize; y < std::min(height, (ty + 1) * kTileSize); ++y)
        for (int x = tx * kTileSize; x < std::min(width, (tx + 1) * kTileSize); ++x) {
          const RayResult r = traceRay(camera.ray(x + 0.5, y + 0.5), traversalStats);
          const Vec3d c = r.color + (1.0 - r.alpha) * background;
          img.at(x, y, 0) = static_cast<float>(c.x());
          img.at(x, y, 1) = static_cast<float>(c.y());
          img.at(x, y, 2) = static_cast<float>(c.z());
          img.at(x, y, 3) = static_cast<float>(r.alpha);
          if (depthChannel >= 0) img.at(x, y, depthChannel) = static_cast<float>(r.depth);
          if (samplesChannel >= 0) img.at(x, y, samplesChannel) = static_cast<float>(r.samples);
          samples += r.samples;
          failures += r.newtonFailures;
        }
      tileStats[tile] = traversalStats;
      tileSamples[tile] = samples;
      tileFailures[tile] = failures;
      const std::size_t finished = done.fetch_add(1) + 1;
      if (progress) progress(static_cast<double>(finished) / static_cast<double>(tileCount));
    }
  });
  for (std::size_t t = 0; t < tileCount; ++t) {
    stats.traversal += tileStats[t];
    stats.samples += tileSamples[t];
    stats.newtonFailures += tileFailures[t];
  }
  return img;
}

}  // namespace vrf::render
