#include "vrf/render/prepared_cache.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <optional>

#include "vrf/accel/face_topology.h"
#include "vrf/core/error.h"
#include "vrf/core/output_plan.h"
#include "vrf/core/version_config.h"
#include "vrf/field/gradient.h"
#include "vrf/io/mesh_files.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/prepared_cache.h"
#include "vrf/io/time_series.h"
#include "vrf/mesh/cell_statistics.h"
#include "vrf/orientation/orientation_model.h"
#include "vrf/render/phase_progress.h"
#include "vrf/render/scene_arrays.h"
#include "vrf/render/scene_input.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

bool holds(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Names of the derived values in the header (io::PreparedCacheHeader::derivedValues).
constexpr std::array<const char*, 3> kBoundsLower{"bounds.lower.x", "bounds.lower.y", "bounds.lower.z"};
constexpr std::array<const char*, 3> kBoundsUpper{"bounds.upper.x", "bounds.upper.y", "bounds.upper.z"};
constexpr const char* kDefaultStep = "default_step";
constexpr const char* kScaleU = "scales.u_max";
constexpr const char* kScaleN = "scales.n_max";
constexpr const char* kScaleS = "scales.s_max";
/// 1 when the stored mesh is in spatial order (mesh.reorder, mesh/spatial_order.h), 0 when in the
/// file's: a render of the cache keeps the order it was prepared with.
constexpr const char* kSpatialOrder = "mesh.spatial_order";

std::optional<double> derivedValue(const io::PreparedCacheHeader& header, std::string_view name) {
  for (const auto& [key, value] : header.derivedValues)
    if (key == name) return value;
  return std::nullopt;
}

}  // namespace

PrepareReport prepareCache(const SceneDesc& scene, const fs::path& sceneDirectory, const fs::path& output,
                           mesh::ValidationPolicy validation, bool quiet) {
  const auto jobStart = Clock::now();
  PrepareReport report;
  if (!scene.input.generator.empty() || scene.input.file.empty())
    throwInputError("vrf prepare", "input", "give a mesh file: a generator's data is made faster than it is read");
  if (!scene.input.timesteps.empty())
    throwInputError("vrf prepare", "input.timesteps", "a cache holds one mesh; prepare each timestep file by itself");
  const fs::path path = resolveInputPath(sceneDirectory, scene.input.file);
  if (io::isPreparedCachePath(path)) throwInputError(path.string(), "", "is a prepared cache already");
  if (io::isTimeSeriesPath(path))
    throwInputError(path.string(), "", "a time series: prepare each of its files by itself");
  if (io::meshTimeValues(path).size() > 1)
    throwInputError(path.string(), "", "stores several time steps; a cache holds one mesh and its data");

  // Every output planned before the work: the cache may not replace one of its sources.
  OutputPlan plan;
  const std::vector<fs::path> files = io::meshFiles(path);
  for (const fs::path& file : files) plan.addInput(file);
  const std::size_t cacheOutput = plan.addOutput(output, "-o");

  io::PreparedCacheContents contents;
  io::PreparedCacheHeader& header = contents.header;
  header.vrfVersion = VRF_VERSION_STRING;
  // Stamped before reading: a source that changes while it is read leaves a cache that is stale.
  for (const fs::path& file : files) header.sources.push_back(io::stampSourceFile(file));
  header.gradientArray = scene.input.gradientArray;

  mesh::HexMesh mesh;
  std::optional<mesh::SpatialOrder> order;  ///< How mesh was renumbered from the file, if it was.
  std::string source;
  {
    auto start = Clock::now();
    PhaseProgress progress(!quiet, "load");
    SceneInputMesh input = loadSceneInput(scene, sceneDirectory, validation);
    mesh = std::move(input.mesh);
    order = std::move(input.order);
    header.derivedValues.emplace_back(kSpatialOrder, order ? 1.0 : 0.0);
    source = std::move(input.source);
    report.warnings = std::move(input.warnings);
    if (mesh.cells.empty()) throwInputError(source, "cells", "the mesh has no cells to render");
    // The scene's cell-only arrays become point data as in a render (SerialFrameSource).
    try {
      const std::vector<std::string> notes = convertSceneCellData(mesh, scene, source);
      report.warnings.insert(report.warnings.end(), notes.begin(), notes.end());
    } catch (const InputError&) {
    }
    report.load = secondsSince(start);
  }
  if (!quiet)
    for (const std::string& w : report.warnings) std::fprintf(stderr, "vrf: %s\n", w.c_str());

  {
    const auto start = Clock::now();
    PhaseProgress progress(!quiet, "gradient");
    field::GradientOptions options;
    options.source = source;
    options.velocityArray = scene.input.velocityArray;
    options.gradientArray = scene.input.gradientArray;
    // The same calls as prepareField's, so the stored J is bitwise the render's.
    const mesh::DataArray* velocity = nullptr;
    try {
      velocity = &field::findVelocity(mesh, options);
    } catch (const InputError&) {
      // A scalar render of another array needs no velocity; without one there is nothing to render.
      if (scene.transferFunction.array.empty()) throw;
    }
    if (velocity) {
      mesh::DataArray gradient = field::computeVelocityGradient(mesh, options).gradient;
      gradient.name = std::string(io::kCachedGradientName);
      header.velocityArray = velocity->name;
      // The scales as prepareField measures them on the same arrays (the name plays no part).
      const orientation::ReferenceScales scales = orientation::measureScales(gradient, velocity);
      header.derivedValues.insert(header.derivedValues.end(),
                                  {{kScaleU, scales.uMax}, {kScaleN, scales.nMax}, {kScaleS, scales.sMax}});
      contents.mesh.pointData.add(*velocity);
      contents.mesh.pointData.add(std::move(gradient));
    }
    const std::string& scalar = scene.transferFunction.array;
    if (!scalar.empty() && scalar != header.velocityArray) {
      const mesh::DataArray* array = mesh.pointData.find(scalar);
      if (!array) throwInputError(source, "transfer_function.array", "no point or cell array named '" + scalar + "'");
      contents.mesh.pointData.add(*array);
    }
    report.gradient = secondsSince(start);
  }

  {
    const auto start = Clock::now();
    PhaseProgress progress(!quiet, "face topology");
    const accel::FaceTopology topology = [&] {
      try {
        return accel::FaceTopology(mesh);
      } catch (const InputError& e) {
        // Face matching names the reordered cells; the user knows the file's numbers.
        if (order) throw InputError(mesh::withInputCellNumbers(e.what(), *order));
        throw;
      }
    }();
    // The bounds and default step as prepareField computes them on the same mesh.
    const Bounds3f bounds = mesh.bounds();
    for (int axis = 0; axis < 3; ++axis) {
      header.derivedValues.emplace_back(kBoundsLower[static_cast<std::size_t>(axis)], static_cast<double>(bounds.lower[axis]));
      header.derivedValues.emplace_back(kBoundsUpper[static_cast<std::size_t>(axis)], static_cast<double>(bounds.upper[axis]));
    }
    header.derivedValues.emplace_back(kDefaultStep, mesh::measureCells(mesh).defaultStep());
    contents.neighbourCells = topology.neighbourCellArray();
    contents.neighbourFaces = topology.neighbourFaceArray();
    report.topology = secondsSince(start);
  }

  {
    const auto start = Clock::now();
    PhaseProgress progress(!quiet, "write");
    contents.mesh.points = std::move(mesh.points);
    contents.mesh.cells = std::move(mesh.cells);
    report.nodes = contents.mesh.nodeCount();
    report.cells = contents.mesh.cellCount();
    mesh = mesh::HexMesh{};
    AtomicOutputFile& file = plan.open(cacheOutput);
    io::writePreparedCache(contents, file);
    report.bytes = file.size();
    plan.commit();
    report.write = secondsSince(start);
  }
  report.total = secondsSince(jobStart);
  return report;
}

bool adaptSceneToPreparedCache(SceneDesc& scene, const fs::path& sceneDirectory, int ranks) {
  if (!scene.input.generator.empty() || scene.input.file.empty()) return false;
  const fs::path path = resolveInputPath(sceneDirectory, scene.input.file);
  if (!io::isPreparedCachePath(path)) return false;
  const std::string source = path.string();
  if (ranks > 1)
    throwInputError(source, "input", "a prepared cache is read by one process; render its source with mpirun");
  if (!scene.input.timesteps.empty())
    throwInputError(source, "input.timesteps", "a prepared cache holds one mesh; it cannot start a timestep sequence");
  const io::PreparedCacheHeader header = io::readPreparedCacheHeader(path);
  io::checkPreparedCacheFresh(header, source);
  const auto prepareWith = [](const std::string& key, const std::string& value) {
    return "; run vrf prepare with --set " + key + "=" + value;
  };
  if (!scene.input.velocityArray.empty() && scene.input.velocityArray != header.velocityArray)
    throwInputError(source, "input.velocity_array",
                    "the cache holds the velocity '" + header.velocityArray + "', the scene asks for '" +
                        scene.input.velocityArray + "'" + prepareWith("input.velocity_array", scene.input.velocityArray));
  if (scene.input.gradientArray != header.gradientArray)
    throwInputError(source, "input.gradient_array",
                    "the cache was prepared with " +
                        (header.gradientArray.empty() ? std::string("the computed gradient") : "'" + header.gradientArray + "'") +
                        ", the scene asks for " +
                        (scene.input.gradientArray.empty() ? std::string("the computed one")
                                                           : "'" + scene.input.gradientArray + "'" +
                                                                 prepareWith("input.gradient_array", scene.input.gradientArray)));
  const std::string& scalar = scene.transferFunction.array;
  const bool scalarOfOwnArray = scene.model == VisualModel::Scalar && !scalar.empty();
  if (!scalarOfOwnArray && header.velocityArray.empty())
    throwInputError(source, "input", "the cache holds no velocity (it was prepared for a scalar render of another array)");
  if (scalarOfOwnArray && !holds(header.pointArrays, scalar))
    throwInputError(source, "transfer_function.array",
                    "the cache holds no array '" + scalar + "'" + prepareWith("transfer_function.array", scalar));
  scene.input.velocityArray = header.velocityArray;
  if (holds(header.pointArrays, std::string(io::kCachedGradientName)))
    scene.input.gradientArray = std::string(io::kCachedGradientName);
  return true;
}

StoredFieldPreparation storedFieldPreparation(const io::PreparedCacheHeader& header) {
  StoredFieldPreparation stored;
  Bounds3f bounds;
  bool haveBounds = true;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const std::optional<double> lower = derivedValue(header, kBoundsLower[axis]);
    const std::optional<double> upper = derivedValue(header, kBoundsUpper[axis]);
    haveBounds = haveBounds && lower && upper;
    if (lower && upper) {
      // Stored from floats: the conversion back is exact.
      bounds.lower[static_cast<Eigen::Index>(axis)] = static_cast<float>(*lower);
      bounds.upper[static_cast<Eigen::Index>(axis)] = static_cast<float>(*upper);
    }
  }
  if (haveBounds) stored.bounds = bounds;
  stored.defaultStep = derivedValue(header, kDefaultStep);
  const std::optional<double> u = derivedValue(header, kScaleU), n = derivedValue(header, kScaleN),
                              s = derivedValue(header, kScaleS);
  if (u && n && s && holds(header.pointArrays, std::string(io::kCachedGradientName)))
    stored.scales = orientation::ReferenceScales{*u, *n, *s};
  return stored;
}

}  // namespace vrf::render
