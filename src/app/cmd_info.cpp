// `vrf info FILE [--scene SCENE.json]`: counts, bounds, arrays with ranges, memory footprint and the
// validation report of a mesh file, as text or (--json) as JSON, plus what a render of it would
// resolve: the camera (automatic framing unless the scene gives one) and the default sample step.
// The comparison scripts in tools/ ask for these instead of re-implementing vrf's rules. Keys are
// documented in README.md.
#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "read_limit_options.h"
#include "vrf/io/read_limits.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/core/atomic_file.h"
#include "vrf/field/velocity_array.h"
#include "vrf/interchange/camera_exchange.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/mesh/cell_statistics.h"
#include "vrf/render/framing_points.h"
#include "vrf/render/render_job.h"
#include "vrf/render/scene.h"

namespace vrf::app {
namespace {

struct InfoOptions {
  std::string file;
  std::string scene;  ///< Resolve this scene's camera instead of the default scene's.
  bool json = false;
  bool strict = false;
};

/// Per-component [min, max] of the finite values, plus the magnitude range for multi-component
/// arrays. Chunks are reduced in order, so the result does not depend on the thread count.
nlohmann::json arrayRanges(const mesh::DataArray& array) {
  const auto comps = static_cast<std::size_t>(array.components);
  const std::size_t tuples = array.tuples();
  constexpr std::size_t kGrain = 1u << 15;
  const std::size_t chunks = (tuples + kGrain - 1) / kGrain;
  const std::size_t slots = comps + 1;  // components, then magnitude
  std::vector<double> lo(chunks * slots, std::numeric_limits<double>::infinity());
  std::vector<double> hi(chunks * slots, -std::numeric_limits<double>::infinity());
  parallelForChunks(tuples, kGrain, [&](std::size_t begin, std::size_t end) {
    const std::size_t chunk = begin / kGrain;
    double* l = &lo[chunk * slots];
    double* h = &hi[chunk * slots];
    for (std::size_t t = begin; t < end; ++t) {
      double squared = 0.0;
      bool finite = true;
      for (std::size_t c = 0; c < comps; ++c) {
        const double v = array.values[t * comps + c];
        if (!std::isfinite(v)) {
          finite = false;
          continue;
        }
        l[c] = std::min(l[c], v);
        h[c] = std::max(h[c], v);
        squared += v * v;
      }
      if (finite) {
        l[comps] = std::min(l[comps], std::sqrt(squared));
        h[comps] = std::max(h[comps], std::sqrt(squared));
      }
    }
  });
  std::vector<double> minimum(slots, std::numeric_limits<double>::infinity());
  std::vector<double> maximum(slots, -std::numeric_limits<double>::infinity());
  for (std::size_t chunk = 0; chunk < chunks; ++chunk)
    for (std::size_t s = 0; s < slots; ++s) {
      minimum[s] = std::min(minimum[s], lo[chunk * slots + s]);
      maximum[s] = std::max(maximum[s], hi[chunk * slots + s]);
    }
  nlohmann::json ranges = nlohmann::json::array();
  for (std::size_t c = 0; c < comps; ++c)
    ranges.push_back(tuples == 0 || minimum[c] > maximum[c] ? nlohmann::json(nullptr)
                                                            : nlohmann::json{minimum[c], maximum[c]});
  nlohmann::json out{{"range", ranges}};
  if (comps > 1 && tuples > 0 && minimum[comps] <= maximum[comps])
    out["magnitude_range"] = {minimum[comps], maximum[comps]};
  return out;
}

nlohmann::json describeArrays(const mesh::FieldSet& set) {
  nlohmann::json arrays = nlohmann::json::array();
  for (const mesh::DataArray& a : set.arrays()) {
    nlohmann::json entry{{"name", a.name},
                         {"components", a.components},
                         {"tuples", a.tuples()},
                         {"source_type", std::string(xmlName(a.sourceType))}};
    entry.update(arrayRanges(a));
    arrays.push_back(std::move(entry));
  }
  return arrays;
}

nlohmann::json describe(const io::LoadedMesh& loaded, const std::string& file) {
  const mesh::HexMesh& m = loaded.mesh;
  const Bounds3f box = m.bounds();
  const auto hexes = static_cast<std::uint64_t>(m.cellCount()) - m.voxelsConverted - m.subdivided.childCells;
  nlohmann::json cellTypes = nlohmann::json::object();
  if (hexes > 0) cellTypes["VTK_HEXAHEDRON"] = hexes;
  if (m.voxelsConverted > 0) cellTypes["VTK_VOXEL"] = m.voxelsConverted;
  // Higher-order cells as the file held them; `cells` counts the linear hexahedra they became.
  if (m.subdivided.quadratic > 0) cellTypes["VTK_QUADRATIC_HEXAHEDRON"] = m.subdivided.quadratic;
  if (m.subdivided.triquadratic > 0) cellTypes["VTK_TRIQUADRATIC_HEXAHEDRON"] = m.subdivided.triquadratic;
  if (m.subdivided.lagrange > 0) cellTypes["VTK_LAGRANGE_HEXAHEDRON"] = m.subdivided.lagrange;
  const mesh::ValidationReport& v = loaded.validation;
  nlohmann::json validation{{"clean", v.clean()},
                            {"inverted_cells", v.invertedCells},
                            {"degenerate_cells", v.degenerateCells},
                            {"non_finite_points", v.nonFinitePoints},
                            {"messages", v.lines()}};
  nlohmann::json nonFinite = nlohmann::json::array();
  for (const mesh::ArrayProblem& a : v.arrays)
    nonFinite.push_back({{"name", a.name}, {"association", a.pointArray ? "point" : "cell"},
                         {"non_finite_values", a.nonFiniteValues}, {"first_tuple", a.firstTuple}});
  validation["non_finite_arrays"] = nonFinite;
  const std::size_t bytes = m.memoryBytes();
  return {{"file", file},
          {"format", loaded.format},
          {"nodes", m.nodeCount()},
          {"cells", m.cellCount()},
          {"cell_types", cellTypes},
          {"subdivided_cells", m.subdivided.childCells},
          {"bounds", box.empty() ? nlohmann::json(nullptr)
                                 : nlohmann::json{{"min", {box.lower.x(), box.lower.y(), box.lower.z()}},
                                                  {"max", {box.upper.x(), box.upper.y(), box.upper.z()}}}},
          {"point_arrays", describeArrays(m.pointData)},
          {"cell_arrays", describeArrays(m.cellData)},
          {"global_node_ids", !m.globalNodeIds.empty()},
          {"memory_bytes", bytes},
          {"bytes_per_cell", m.cellCount() > 0 ? static_cast<double>(bytes) / static_cast<double>(m.cellCount()) : 0.0},
          {"validation", validation}};
}

/// The camera and step a render of `mesh` would use: resolveCamera and the default step, the same
/// code the renderer runs (render_job.cpp, mesh/cell_statistics.h).
nlohmann::json describeRender(const mesh::HexMesh& mesh, const std::string& file, const std::string& sceneFile) {
  const render::SceneDesc scene =
      sceneFile.empty() ? render::SceneDesc{} : render::parseScene(readWholeFile(sceneFile), sceneFile);
  const double step = mesh::measureCells(mesh).defaultStep();
  // An empty mesh has nothing to frame: no automatic camera.
  const bool framed = !scene.camera.automatic || !mesh.bounds().empty();
  const nlohmann::json camera =
      framed ? nlohmann::json::parse(interchange::vrfCameraJson(render::resolveCamera(
                   scene, mesh.bounds(), render::meshFramingPoints(mesh.points, mesh.bounds(), nullptr))))
             : nlohmann::json(nullptr);
  // The velocity a render would read, by the renderer's own rule (field/velocity_array.h); when
  // there is none, or two candidates, the render's message instead.
  nlohmann::json velocity = nullptr, velocityProblem = nullptr;
  try {
    const field::VelocityArray chosen = field::resolveVelocityArray(mesh, scene.input.velocityArray, file);
    velocity = {{"name", chosen.name}, {"association", std::string(field::associationName(chosen.association))}};
  } catch (const InputError& e) {
    velocityProblem = e.what();
  }
  return {{"velocity_array", velocity},
          {"velocity_array_problem", velocityProblem},
          {"camera", camera},
          {"camera_automatic", scene.camera.automatic},
          {"image", {scene.image.width, scene.image.height}},
          {"default_step", step},
          {"default_unit_distance", 2.0 * step}};
}

/// The time steps a file stores (EnSight Gold, Exodus II, CGNS), which `vrf render` renders one
/// frame each when there are two or more: {count, values} in step order; null for other formats.
nlohmann::json describeTimeSteps(const std::string& file) {
  const std::filesystem::path path(file);
  if (io::lowerExtension(path) != ".case" && !io::isExodusPath(path) && !io::isCgnsPath(path)) return nullptr;
  const std::vector<double> times = io::meshTimeValues(path);
  return {{"count", times.size()}, {"values", times}};
}

std::string formatRange(const nlohmann::json& range) {
  if (range.is_null()) return "(no finite values)";
  char text[96];
  std::snprintf(text, sizeof text, "[%.9g, %.9g]", range[0].get<double>(), range[1].get<double>());
  return text;
}

void printText(const nlohmann::json& info) {
  std::cout << info["file"].get<std::string>() << " (" << info["format"].get<std::string>() << ")\n";
  std::cout << "  nodes: " << info["nodes"] << "\n  cells: " << info["cells"];
  for (const auto& [type, count] : info["cell_types"].items()) std::cout << "  " << type << ": " << count;
  if (info["subdivided_cells"] > 0)
    std::cout << "  (higher-order cells subdivided into " << info["subdivided_cells"] << " linear hexahedra)";
  std::cout << "\n";
  if (!info["bounds"].is_null()) {
    const auto& b = info["bounds"];
    std::printf("  bounds: x [%.9g, %.9g]  y [%.9g, %.9g]  z [%.9g, %.9g]\n", b["min"][0].get<double>(),
                b["max"][0].get<double>(), b["min"][1].get<double>(), b["max"][1].get<double>(),
                b["min"][2].get<double>(), b["max"][2].get<double>());
    std::fflush(stdout);
  }
  for (const char* kind : {"point_arrays", "cell_arrays"}) {
    std::cout << "  " << (kind[0] == 'p' ? "point" : "cell") << " arrays: " << info[kind].size() << "\n";
    for (const auto& a : info[kind]) {
      std::cout << "    " << a["name"].get<std::string>() << " (" << a["components"] << " x "
                << a["source_type"].get<std::string>() << ")";
      if (a["components"] == 1)
        std::cout << " range " << formatRange(a["range"][0]);
      else if (a.contains("magnitude_range"))
        std::cout << " |v| range " << formatRange(a["magnitude_range"]);
      std::cout << "\n";
    }
  }
  if (const auto& v = info["velocity_array"]; !v.is_null())
    std::cout << "  velocity: " << v["association"].get<std::string>() << " array '" << v["name"].get<std::string>()
              << "'" << (v["association"] == "cell" ? " (a render converts it to point data)" : "") << "\n";
  else
    std::cout << "  velocity: none (" << info["velocity_array_problem"].get<std::string>() << ")\n";
  if (const auto& c = info["camera"]; !c.is_null())
    std::printf("  camera (%s): position [%.9g, %.9g, %.9g] focal point [%.9g, %.9g, %.9g]\n",
                info["camera_automatic"].get<bool>() ? "automatic" : "scene", c["position"][0].get<double>(),
                c["position"][1].get<double>(), c["position"][2].get<double>(), c["focal_point"][0].get<double>(),
                c["focal_point"][1].get<double>(), c["focal_point"][2].get<double>());
  if (const auto& steps = info["time_steps"]; !steps.is_null() && steps["count"].get<std::size_t>() > 0) {
    std::cout << "  time steps: " << steps["count"] << " (";
    for (std::size_t i = 0; i < steps["values"].size(); ++i) {
      std::printf("%s%.9g", i > 0 ? ", " : "", steps["values"][i].get<double>());
      std::fflush(stdout);
    }
    std::cout << ")" << (steps["count"].get<std::size_t>() > 1 ? "; vrf render renders one frame per step" : "")
              << "\n";
  }
  std::printf("  default step: %.9g\n", info["default_step"].get<double>());
  std::printf("  memory: %.1f MiB (%.1f bytes/cell)\n",
              info["memory_bytes"].get<double>() / (1024.0 * 1024.0), info["bytes_per_cell"].get<double>());
  std::fflush(stdout);
  const auto& v = info["validation"];
  if (v["clean"].get<bool>()) {
    std::cout << "  validation: ok\n";
  } else {
    std::cout << "  validation: " << v["messages"].size() << " problem(s)\n";
    for (const auto& line : v["messages"]) std::cout << "    " << line.get<std::string>() << "\n";
  }
}

}  // namespace

void registerInfoCommand(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Describe a mesh file: counts, bounds, arrays, memory, validation");
  cmd->add_option("file", options->file, "Mesh file (.vtk, .vtu, .pvtu)")->required();
  cmd->add_flag("--json", options->json, "Print JSON (keys documented in README.md)");
  cmd->add_option("--scene", options->scene,
                  "Report the camera this scene resolves to for FILE (default: the automatic camera at 512x512)");
  cmd->add_flag("--strict", options->strict, "Exit with status 1 if validation finds problems");
  addReadLimitOptions(*cmd);
  cmd->callback([options] {
    io::LoadedMesh loaded = io::readMesh(options->file, {mesh::ValidationPolicy::Warn});
    nlohmann::json info = describe(loaded, options->file);
    info.update(describeRender(loaded.mesh, options->file, options->scene));
    info["time_steps"] = describeTimeSteps(options->file);
    const std::uint64_t budget = io::defaultReadLimits().memoryBudgetBytes;
    info["memory_budget_bytes"] = budget;
    if (options->json) {
    // Array and file names are bytes from the input: any that are not UTF-8 print as U+FFFD.
      std::cout << info.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    } else {
      printText(info);
      std::cout << "  memory budget: " << io::describeBytes(budget) << " (--max-memory)\n";
    }
    std::cout.flush();
    if (options->strict && !loaded.validation.clean())
      throwInputError(options->file, "validation", loaded.validation.lines().front());
  });
}

}  // namespace vrf::app
