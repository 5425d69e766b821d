#include "vrf/gen/generator.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"

namespace vrf::gen {
namespace {

/// Nodes or cells per parallel task inside one fill call.
constexpr std::size_t kGrain = 4096;

/// Writes `count` doubles as `type` (Float32 or Float64) at `out`.
void store(const double* values, std::size_t count, ScalarType type, std::byte* out) {
  if (type == ScalarType::Float64) {
    std::memcpy(out, values, count * sizeof(double));
    return;
  }
  for (std::size_t i = 0; i < count; ++i) {
    const auto narrow = static_cast<float>(values[i]);
    std::memcpy(out + i * sizeof narrow, &narrow, sizeof narrow);
  }
}

/// A point-array producer: `evaluate(node, values)` writes `components` doubles per node.
template <class Evaluate>
std::function<void(std::uint64_t, std::uint64_t, std::span<std::byte>)> pointProducer(int components, ScalarType type,
                                                                                      Evaluate evaluate) {
  return [components, type, evaluate](std::uint64_t begin, std::uint64_t end, std::span<std::byte> out) {
    const std::size_t tupleBytes = scalarSize(type) * static_cast<std::size_t>(components);
    parallelForChunks(static_cast<std::size_t>(end - begin), kGrain, [&](std::size_t from, std::size_t to) {
      std::array<double, 9> values{};
      for (std::size_t i = from; i < to; ++i) {
        evaluate(begin + i, values.data());
        store(values.data(), static_cast<std::size_t>(components), type, out.data() + i * tupleBytes);
      }
    });
  };
}

void gradientValues(const Flow& flow, const Vec3d& x, double* out) {
  const Mat3d j = flow.gradient(x);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = j(r, c);
}

int parseCount(std::string_view text) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size() || value < 1)
    throwInputError("--resolution", "", std::string("'").append(text).append("' is not a positive integer"));
  return value;
}

}  // namespace

Dataset::Dataset(const GenerateOptions& options) : options_(options), flow_(makeFlow(options.flow, options.parameters)) {
  if (!(options.jitter >= 0.0 && options.jitter <= kMaxJitter)) {
    char text[96];
    std::snprintf(text, sizeof text, "must be in [0, %g], got %g", kMaxJitter, options.jitter);
    throwInputError("--jitter", "", text);
  }
  if (options.precision != ScalarType::Float32 && options.precision != ScalarType::Float64)
    throwInputError("--precision", "", "must be float32 or float64");
  const FlowDomain domain = flow_->domain();
  shape_ = makeShape(domain, options.resolution.value_or(domain.resolution));
}

Vec3d Dataset::position(std::uint64_t node) const {
  const Vec3d x = jitteredNode(*shape_, node, options_.jitter, options_.seed);
  if (options_.precision != ScalarType::Float32) return x;
  // Each component rounded to the float that is stored, one by one through a volatile float:
  // Eigen's x.cast<float>().cast<double>() lost the round trip for x and y in Release (GCC -O3),
  // so the fields were evaluated up to half a float ulp away from the stored points.
  Vec3d rounded;
  for (int i = 0; i < 3; ++i) {
    const volatile float component = static_cast<float>(x[i]);
    rounded[i] = static_cast<double>(component);
  }
  return rounded;
}

void Dataset::fillNodes(std::span<const std::uint64_t> nodeIds, mesh::HexMesh& mesh) const {
  const std::size_t nodes = nodeIds.size();
  mesh.points.resize(nodes);
  mesh::DataArray velocity{std::string(kVelocityArray), 3, std::vector<float>(3 * nodes), options_.precision};
  mesh::DataArray gradient{std::string(kGradientArray), 9, {}, options_.precision};
  if (options_.gradient) gradient.values.resize(9 * nodes);
  parallelForChunks(nodes, kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t n = begin; n < end; ++n) {
      const Vec3d x = position(nodeIds[n]);
      mesh.points[n] = x.cast<float>();
      const Vec3d v = flow_->velocity(x);
      for (int c = 0; c < 3; ++c) velocity.values[3 * n + static_cast<std::size_t>(c)] = static_cast<float>(v[c]);
      if (!options_.gradient) continue;
      std::array<double, 9> j{};
      gradientValues(*flow_, x, j.data());
      for (std::size_t c = 0; c < 9; ++c) gradient.values[9 * n + c] = static_cast<float>(j[c]);
    }
  });
  mesh.pointData.add(std::move(velocity));
  if (options_.gradient) mesh.pointData.add(std::move(gradient));
}

mesh::HexMesh Dataset::toMesh() const {
  mesh::HexMesh mesh;
  const auto nodes = static_cast<std::size_t>(shape_->nodeCount());
  const auto cells = static_cast<std::size_t>(shape_->cellCount());
  std::vector<std::uint64_t> ids(nodes);
  for (std::size_t n = 0; n < nodes; ++n) ids[n] = n;
  fillNodes(ids, mesh);
  mesh.cells.resize(cells);
  parallelForChunks(cells, kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      const CellNodes cellIds = shape_->cell(c);
      for (std::size_t k = 0; k < 8; ++k) mesh.cells[c][k] = static_cast<mesh::NodeId>(cellIds[k]);
    }
  });
  return mesh;
}

mesh::HexMesh Dataset::toMeshPart(std::uint64_t cellBegin, std::uint64_t cellEnd) const {
  if (cellBegin > cellEnd || cellEnd > shape_->cellCount())
    throw InternalError("Dataset::toMeshPart: cell range [" + std::to_string(cellBegin) + ", " +
                        std::to_string(cellEnd) + ") outside the " + std::to_string(shape_->cellCount()) + " cells");
  mesh::HexMesh mesh;
  const auto cells = static_cast<std::size_t>(cellEnd - cellBegin);
  std::vector<CellNodes> cellIds(cells);
  std::uint64_t lowest = UINT64_MAX, highest = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    cellIds[c] = shape_->cell(cellBegin + c);
    for (const std::uint64_t id : cellIds[c]) {
      lowest = std::min(lowest, id);
      highest = std::max(highest, id);
    }
  }
  // The part's nodes in ascending global id. A cell range of a structured shape spans a narrow
  // id range: then a table over it numbers the nodes in one pass (sorting the 8 ids of every cell
  // and a binary search per corner cost seconds per million cells); a range wider than the
  // corners themselves (a wrap-around) keeps the sort, so the table never outgrows them.
  std::vector<std::uint64_t> nodes;
  const std::uint64_t span = cells == 0 ? 0 : highest - lowest + 1;
  mesh.cells.resize(cells);
  if (span <= 8 * static_cast<std::uint64_t>(cells)) {
    constexpr std::uint32_t kUnused = UINT32_MAX;
    std::vector<std::uint32_t> local(static_cast<std::size_t>(span), kUnused);
    for (const CellNodes& ids : cellIds)
      for (const std::uint64_t id : ids) local[static_cast<std::size_t>(id - lowest)] = 0;
    for (std::size_t i = 0; i < local.size(); ++i)
      if (local[i] != kUnused) {
        local[i] = static_cast<std::uint32_t>(nodes.size());
        nodes.push_back(lowest + i);
      }
    for (std::size_t c = 0; c < cells; ++c)
      for (std::size_t k = 0; k < 8; ++k) mesh.cells[c][k] = local[static_cast<std::size_t>(cellIds[c][k] - lowest)];
  } else {
    nodes.reserve(cells * 8);
    for (const CellNodes& ids : cellIds) nodes.insert(nodes.end(), ids.begin(), ids.end());
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    for (std::size_t c = 0; c < cells; ++c)
      for (std::size_t k = 0; k < 8; ++k)
        mesh.cells[c][k] =
            static_cast<mesh::NodeId>(std::lower_bound(nodes.begin(), nodes.end(), cellIds[c][k]) - nodes.begin());
  }
  fillNodes(nodes, mesh);
  mesh.globalNodeIds.assign(nodes.begin(), nodes.end());
  return mesh;
}

io::VtuGrid Dataset::describe() const {
  io::VtuGrid grid;
  grid.points = shape_->nodeCount();
  grid.cells = shape_->cellCount();
  grid.pointType = options_.precision;
  const ScalarType type = options_.precision;
  grid.fillPoints = pointProducer(3, type, [this](std::uint64_t n, double* out) {
    const Vec3d x = position(n);
    std::copy(x.data(), x.data() + 3, out);
  });
  grid.fillConnectivity = [this](std::uint64_t begin, std::uint64_t end, std::span<std::int64_t> out) {
    parallelForChunks(static_cast<std::size_t>(end - begin), kGrain, [&](std::size_t from, std::size_t to) {
      for (std::size_t i = from; i < to; ++i) {
        const CellNodes ids = shape_->cell(begin + i);
        for (std::size_t k = 0; k < 8; ++k) out[8 * i + k] = static_cast<std::int64_t>(ids[k]);
      }
    });
  };
  grid.pointData.push_back({std::string(kVelocityArray), 3, type, grid.points,
                            pointProducer(3, type, [this](std::uint64_t n, double* out) {
                              const Vec3d v = flow_->velocity(position(n));
                              std::copy(v.data(), v.data() + 3, out);
                            })});
  if (options_.gradient)
    grid.pointData.push_back({std::string(kGradientArray), 9, type, grid.points,
                              pointProducer(9, type, [this](std::uint64_t n, double* out) {
                                gradientValues(*flow_, position(n), out);
                              })});
  return grid;
}

mesh::HexMesh generateMesh(const GenerateOptions& options) { return Dataset(options).toMesh(); }

void generateVtu(const GenerateOptions& options, const std::filesystem::path& path,
                 const io::VtuWriteOptions& writeOptions) {
  const Dataset dataset(options);
  io::writeVtu(dataset.describe(), path, writeOptions);
}

std::array<int, 3> parseResolution(std::string_view text, const std::array<int, 3>& defaults) {
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (parts.size() == 3) return {parseCount(parts[0]), parseCount(parts[1]), parseCount(parts[2])};
  if (parts.size() != 1)
    throwInputError("--resolution", "", "expected N or NX,NY,NZ, got '" + std::string(text) + "'");
  const double scale = static_cast<double>(parseCount(parts[0])) / static_cast<double>(defaults[0]);
  std::array<int, 3> out{};
  for (std::size_t k = 0; k < 3; ++k)
    out[k] = std::max(1, static_cast<int>(std::lround(scale * static_cast<double>(defaults[k]))));
  return out;
}

ScalarType parsePrecision(std::string_view text) {
  if (text == "float32") return ScalarType::Float32;
  if (text == "float64") return ScalarType::Float64;
  throwInputError("--precision", "", "expected float32 or float64, got '" + std::string(text) + "'");
}

}  // namespace vrf::gen
