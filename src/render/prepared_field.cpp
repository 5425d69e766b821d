#include "vrf/render/prepared_field.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/field/gradient.h"
#include "vrf/mesh/cell_statistics.h"
#include "vrf/parallel/collective_failure.h"

namespace vrf::render {
namespace {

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
    if (array == nullptr)
      throwInputError(source, "transfer_function.array",
                      mesh.cellData.find(tf.array) ? "'" + tf.array + "' is cell data; it must be converted to point data first"
                                                   : "no point or cell array named '" + tf.array + "'");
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
                           const DistributedFieldContext* context, StoredFieldPreparation stored) {
  PreparedField out;
  out.mesh = &mesh;
  if (context) {
    if (context->trustedNodes.size() != mesh.nodeCount())
      throw InternalError("prepareField: trusted-node mask does not match the mesh");
    out.bounds = context->bounds;
    out.defaultStep = context->defaultStep;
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
  // The cell statistics run beside the field's work, as a second task: the gradient begins with
  // serial passes (the corner counts, the zero fill of its output) that would otherwise leave a
  // thread idle. Both are deterministic, so the results are those of running them in turn.
  std::exception_ptr failure;
  std::exception_ptr statisticsFailure;
  parallelForChunks(2, 1, [&](std::size_t task, std::size_t) {
    if (task == 0) {
      if (context) return;
      try {
        // A prepared cache brings the bounds and the default step (render/prepared_cache.h).
        out.bounds = stored.bounds ? *stored.bounds : mesh.bounds();
        out.defaultStep = stored.defaultStep ? *stored.defaultStep : mesh::measureCells(mesh).defaultStep();
      } catch (...) {
        statisticsFailure = std::current_exception();
      }
      return;
    }
    try {
      if (scene.model == VisualModel::Scalar) {
        extractScalar(mesh, scene, source, context, out);
      } else {
        field::GradientOptions options;
        options.source = source;
        options.velocityArray = scene.input.velocityArray;
        options.gradientArray = scene.input.gradientArray;
        out.velocity = &field::findVelocity(mesh, options);
        if (stored.gradient) {
          if (stored.gradient->components != 9 || stored.gradient->tuples() != mesh.nodeCount())
            throw InternalError("prepareField: the stored gradient does not match the mesh");
          out.gradient = std::move(*stored.gradient);
          out.gradient.name = std::string(field::kVelocityGradientName);
        } else {
          out.gradient = field::computeVelocityGradient(mesh, options).gradient;
        }
        scales = stored.gradient && stored.scales
                     ? *stored.scales
                     : orientation::measureScales(out.gradient, out.velocity,
                                                  context ? context->trustedNodes : std::span<const std::uint8_t>{});
      }
    } catch (...) {
      failure = std::current_exception();
    }
  });
  if (statisticsFailure) std::rethrow_exception(statisticsFailure);
  if (!context && failure) std::rethrow_exception(failure);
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

}  // namespace vrf::render
