#include "vrf/orientation/derive_pipeline.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"

namespace vrf::orientation {
namespace {

constexpr std::size_t kGrain = 1u << 13;

void checkGeometry(const DeriveOptions& o) {
  const std::string& src = o.gradient.source;
  if (o.box && !((o.box->lower.array() <= o.box->upper.array()).all()))
    throwInputError(src, "clip box", "lower corner is above the upper corner");
  for (const ClipPlane& p : o.planes)
    if (!(p.normal.norm() > 0.0) || !p.normal.allFinite() || !p.origin.allFinite())
      throwInputError(src, "clip plane", "the normal must be a nonzero finite vector");
  if (o.threshold && !(o.threshold->lower <= o.threshold->upper))
    throwInputError(src, "threshold '" + o.threshold->array + "'", "lower bound is above the upper bound");
}

/// Value a threshold tests at node n.
double thresholdValue(const mesh::DataArray& a, int component, std::size_t n) {
  if (component >= 0) return static_cast<double>(a.at(n, component));
  double s = 0.0;
  for (int k = 0; k < a.components; ++k) {
    const auto v = static_cast<double>(a.at(n, k));
    s += v * v;
  }
  return a.components == 1 ? static_cast<double>(a.at(n, 0)) : std::sqrt(s);
}

const mesh::DataArray& thresholdArray(const mesh::HexMesh& m, const Threshold& t, const std::string& src) {
  const mesh::DataArray* a = m.pointData.find(t.array);
  if (!a) throwInputError(src, "threshold", "no point array named '" + t.array + "'");
  if (t.component >= a->components)
    throwInputError(src, "threshold '" + t.array + "'",
                    "component " + std::to_string(t.component) + " out of range (array has " +
                        std::to_string(a->components) + ")");
  return *a;
}

/// Keep flag per cell: centroid in the box and on the kept side of every plane, all nodes pass
/// the threshold.
std::vector<std::uint8_t> selectCells(const mesh::HexMesh& m, const DeriveOptions& o) {
  const mesh::DataArray* th = o.threshold ? &thresholdArray(m, *o.threshold, o.gradient.source) : nullptr;
  std::vector<std::uint8_t> keep(m.cellCount(), 1);
  parallelForChunks(m.cellCount(), kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      const mesh::Hex& hex = m.cells[c];
      Vec3d centroid = Vec3d::Zero();
      for (mesh::NodeId n : hex) centroid += m.points[n].cast<double>();
      centroid /= 8.0;
      bool inside = !o.box || ((centroid.array() >= o.box->lower.array()).all() &&
                               (centroid.array() <= o.box->upper.array()).all());
      for (const ClipPlane& p : o.planes) inside = inside && (centroid - p.origin).dot(p.normal) >= 0.0;
      if (inside && th)
        for (mesh::NodeId n : hex) {
          const double v = thresholdValue(*th, o.threshold->component, n);
          inside = inside && v >= o.threshold->lower && v <= o.threshold->upper;
        }
      keep[c] = inside ? 1 : 0;
    }
  });
  return keep;
}

mesh::DataArray subset(const mesh::DataArray& a, const std::vector<std::uint64_t>& tuples) {
  mesh::DataArray out;
  out.name = a.name;
  out.components = a.components;
  out.sourceType = a.sourceType;
  const auto nc = static_cast<std::size_t>(a.components);
  out.values.resize(tuples.size() * nc);
  for (std::size_t t = 0; t < tuples.size(); ++t)
    std::copy_n(a.values.begin() + static_cast<std::ptrdiff_t>(tuples[t] * nc), nc,
                out.values.begin() + static_cast<std::ptrdiff_t>(t * nc));
  return out;
}

}  // namespace

mesh::HexMesh extractCells(const mesh::HexMesh& input, const std::vector<std::uint8_t>& keep) {
  constexpr mesh::NodeId kUnused = std::numeric_limits<mesh::NodeId>::max();
  std::vector<mesh::NodeId> newId(input.nodeCount(), kUnused);
  std::vector<std::uint64_t> keptCells;
  for (std::size_t c = 0; c < input.cellCount(); ++c)
    if (keep[c]) {
      keptCells.push_back(c);
      for (mesh::NodeId n : input.cells[c]) newId[n] = 0;  // mark used
    }
  std::vector<std::uint64_t> keptNodes;
  for (std::size_t n = 0; n < input.nodeCount(); ++n)
    if (newId[n] != kUnused) {
      newId[n] = static_cast<mesh::NodeId>(keptNodes.size());
      keptNodes.push_back(n);
    }
  mesh::HexMesh out;
  out.points.reserve(keptNodes.size());
  for (std::uint64_t n : keptNodes) out.points.push_back(input.points[n]);
  out.cells.reserve(keptCells.size());
  for (std::uint64_t c : keptCells) {
    mesh::Hex hex = input.cells[c];
    for (mesh::NodeId& n : hex) n = newId[n];
    out.cells.push_back(hex);
  }
  for (const mesh::DataArray& a : input.pointData.arrays()) out.pointData.add(subset(a, keptNodes));
  for (const mesh::DataArray& a : input.cellData.arrays()) out.cellData.add(subset(a, keptCells));
  if (!input.globalNodeIds.empty())
    for (std::uint64_t n : keptNodes) out.globalNodeIds.push_back(input.globalNodeIds[n]);
  return out;
}

DeriveResult deriveMesh(const mesh::HexMesh& input, const DeriveOptions& options) {
  checkGeometry(options);
  const bool needVelocity = options.gradient.gradientArray.empty() ||
                            options.orientation.method == Method::Tensor || options.derived.speed;
  const mesh::DataArray* velocity = needVelocity ? &field::findVelocity(input, options.gradient) : nullptr;

  DeriveResult result;
  field::GradientResult gradient = field::computeVelocityGradient(input, options.gradient);
  result.nodesWithoutValidCorner = gradient.nodesWithoutValidCorner;
  result.scales = measureScales(gradient.gradient, velocity);
  result.config = calibrate(options.orientation, result.scales, options.scales);
  const NodeStates states = computeNodeStates(result.config, gradient.gradient, velocity);
  for (std::uint8_t c : states.flakeCase) ++result.caseCounts[c];

  mesh::HexMesh out = input;
  for (mesh::DataArray& a : field::deriveKinematics(gradient.gradient, velocity, options.derived))
    out.pointData.add(std::move(a));
  for (mesh::DataArray& a : toPointArrays(states)) out.pointData.add(std::move(a));
  out.pointData.add(std::move(gradient.gradient));

  if (options.box || !options.planes.empty() || options.threshold) {
    const std::vector<std::uint8_t> keep = selectCells(out, options);
    const auto kept = static_cast<std::uint64_t>(std::count(keep.begin(), keep.end(), std::uint8_t{1}));
    result.cellsRemoved = out.cellCount() - kept;
    if (result.cellsRemoved > 0) out = extractCells(out, keep);
  }
  result.mesh = std::move(out);
  return result;
}

}  // namespace vrf::orientation
