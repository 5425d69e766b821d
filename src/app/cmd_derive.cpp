// `vrf derive IN -o OUT.vtu`: velocity gradient -> orientation model -> optional clip / threshold,
// written as a .vtu with the per-node arrays velocity_gradient, vrf_normal, vrf_axis, vrf_case,
// vrf_weights and the requested derived arrays (see vrf/orientation/derive_pipeline.h).
#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "read_limit_options.h"
#include "vrf/core/error.h"
#include "vrf/core/output_plan.h"
#include "vrf/field/cell_to_point.h"
#include "vrf/field/velocity_array.h"
#include "vrf/io/mesh_files.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/vtu_writer.h"
#include "vrf/orientation/derive_pipeline.h"

namespace vrf::app {
namespace {

struct DeriveCliOptions {
  std::string invalid = "error";
  std::string input;
  std::string output;
  std::string method = "tensor";
  std::string placement = "sample";
  std::string solver = "closed-form";
  std::string derived;
  std::string gradientArray;
  std::string velocityArray;
  std::string clipBox;
  std::vector<std::string> clipPlanes;
  std::string threshold;
  int thresholdComponent = -1;
  std::optional<double> s0;
  std::optional<double> epsJ;
  std::optional<double> tau;
};

constexpr std::string_view kCommand = "vrf derive";

/// Parses exactly `count` comma-separated numbers of option `option`.
std::vector<double> parseNumbers(const std::string& text, std::size_t count, std::string_view option) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    double v = 0.0;
    const char* first = text.data() + start;
    const char* last = text.data() + comma;
    const auto [end, error] = std::from_chars(first, last, v);
    if (error != std::errc() || end != last || first == last)
      throwInputError(kCommand, option, "'" + text + "' is not a list of " + std::to_string(count) + " numbers");
    values.push_back(v);
    start = comma + 1;
  }
  if (values.size() != count)
    throwInputError(kCommand, option, "'" + text + "' has " + std::to_string(values.size()) + " numbers, expected " +
                                          std::to_string(count));
  return values;
}

/// "NAME:LO:HI" -> Threshold (LO or HI may be empty for an open side).
orientation::Threshold parseThreshold(const std::string& text, int component) {
  const std::size_t second = text.rfind(':');
  const std::size_t first = second == std::string::npos || second == 0 ? std::string::npos : text.rfind(':', second - 1);
  if (first == std::string::npos || first == 0)
    throwInputError(kCommand, "--threshold", "'" + text + "' is not NAME:LO:HI");
  orientation::Threshold t;
  t.array = text.substr(0, first);
  t.component = component;
  const auto bound = [&](const std::string& part, double& out) {
    if (!part.empty()) out = parseNumbers(part, 1, "--threshold")[0];
  };
  bound(text.substr(first + 1, second - first - 1), t.lower);
  bound(text.substr(second + 1), t.upper);
  return t;
}

orientation::DeriveOptions toPipelineOptions(const DeriveCliOptions& o) {
  orientation::DeriveOptions d;
  d.gradient.source = o.input;
  d.gradient.velocityArray = o.velocityArray;
  d.gradient.gradientArray = o.gradientArray;
  d.orientation.method = o.method == "eigen" ? orientation::Method::Eigen : orientation::Method::Tensor;
  d.orientation.placement = o.placement == "node" ? orientation::Placement::Node : orientation::Placement::Sample;
  d.orientation.solver = o.solver == "gsl" ? orientation::EigenSolver::Gsl : orientation::EigenSolver::ClosedForm;
  if (o.epsJ) d.orientation.eigen.epsJ = *o.epsJ;
  if (o.tau) d.orientation.eigen.tau = *o.tau;
  d.scales.s0 = o.s0;
  d.derived = field::parseDerivedSelection(o.derived, kCommand);
  if (!o.clipBox.empty()) {
    const std::vector<double> b = parseNumbers(o.clipBox, 6, "--clip-box");
    d.box = orientation::ClipBox{Vec3d(b[0], b[1], b[2]), Vec3d(b[3], b[4], b[5])};
  }
  for (const std::string& plane : o.clipPlanes) {
    const std::vector<double> p = parseNumbers(plane, 6, "--clip-plane");
    d.planes.push_back({Vec3d(p[0], p[1], p[2]), Vec3d(p[3], p[4], p[5])});
  }
  if (!o.threshold.empty()) d.threshold = parseThreshold(o.threshold, o.thresholdComponent);
  return d;
}

void run(const DeriveCliOptions& o) {
  const orientation::DeriveOptions options = toPipelineOptions(o);
  // The output is checked before the (long) derivation: not an input, not a device or FIFO.
  OutputPlan plan;
  for (const std::filesystem::path& file : io::meshFiles(o.input)) plan.addInput(file);
  const std::size_t output = plan.addOutput(o.output, "-o");
  io::LoadedMesh loaded =
      io::readMesh(o.input, {o.invalid == "warn" ? mesh::ValidationPolicy::Warn : mesh::ValidationPolicy::Error});
  for (const std::string& warning : loaded.warnings) std::fprintf(stderr, "vrf: %s\n", warning.c_str());
  // A velocity held as cell data only is converted to point data (kept in the output too). When
  // no velocity can be chosen, deriveMesh says so if it needs one (not with --gradient-array alone).
  std::optional<field::VelocityArray> velocity;
  try {
    velocity = field::resolveVelocityArray(loaded.mesh, o.velocityArray, o.input);
  } catch (const InputError&) {
  }
  if (velocity && velocity->association == field::Association::Cell)
    if (const std::optional<std::string> note = field::addPointDataFromCells(loaded.mesh, velocity->name, o.input))
      std::fprintf(stderr, "vrf: %s\n", note->c_str());
  const orientation::DeriveResult r = orientation::deriveMesh(loaded.mesh, options);
  io::writeVtu(r.mesh, plan.open(output));
  plan.commit();
  std::printf("%s: %zu nodes, %zu cells (%llu removed); method %s; vrf_case iso %llu, 1: %llu, 2: %llu, 3: %llu\n",
              o.output.c_str(), r.mesh.nodeCount(), r.mesh.cellCount(),
              static_cast<unsigned long long>(r.cellsRemoved), o.method.c_str(),
              static_cast<unsigned long long>(r.caseCounts[0]), static_cast<unsigned long long>(r.caseCounts[1]),
              static_cast<unsigned long long>(r.caseCounts[2]), static_cast<unsigned long long>(r.caseCounts[3]));
  if (r.nodesWithoutValidCorner > 0)
    std::fprintf(stderr, "vrf: warning: %llu node(s) in no valid cell corner got a zero gradient\n",
                 static_cast<unsigned long long>(r.nodesWithoutValidCorner));
  std::fflush(stdout);
}

}  // namespace

void registerDeriveCommand(CLI::App& app) {
  auto o = std::make_shared<DeriveCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "derive", "Compute the velocity gradient and the flake orientation per node, optionally clip, write .vtu");
  cmd->add_option("input", o->input, "Mesh file (.vtk, .vtu, .pvtu) with a velocity point array")->required();
  cmd->add_option("-o,--output", o->output, "Output .vtu")->required();
  cmd->add_option("--method", o->method, "Orientation model")->check(CLI::IsMember({"tensor", "eigen"}));
  cmd->add_option("--placement", o->placement,
                  "Where the renderer evaluates the model; the node arrays written are the same either way")
      ->check(CLI::IsMember({"node", "sample"}));
  cmd->add_option("--solver", o->solver, "Eigen solver")->check(CLI::IsMember({"closed-form", "gsl"}));
  cmd->add_option("--derived", o->derived, "Extra point arrays: strain, strain6, vorticity, q, speed (comma-separated)");
  cmd->add_option("--use-gradient-array", o->gradientArray, "Take J from this 9-component point array (row-major du_i/dx_j)");
  cmd->add_option("--velocity", o->velocityArray,
                  "Velocity array, point or cell data (default: velocity, U, vel or V in any case, else the only "
                  "3-component array)");
  cmd->add_option("--s0", o->s0, "Tensor method alignment shear rate (default 1e-3 max|n|)");
  cmd->add_option("--eps-j", o->epsJ, "Eigen method: ISO where |J_dev| < eps_J max|J_dev| (default 1e-6)");
  cmd->add_option("--tau", o->tau, "Eigen method: blend width of smoothstep(-tau, tau, lambda_r/nu) (default 0.05)");
  cmd->add_option("--clip-box", o->clipBox, "Keep cells with centroid in x0,y0,z0,x1,y1,z1");
  cmd->add_option("--clip-plane", o->clipPlanes, "Keep cells with (centroid - o).n >= 0: ox,oy,oz,nx,ny,nz (repeatable)");
  cmd->add_option("--threshold", o->threshold, "Keep cells whose nodes all have NAME in [LO, HI]: NAME:LO:HI");
  cmd->add_option("--threshold-component", o->thresholdComponent, "Component tested by --threshold (-1 = magnitude)");
  cmd->add_option("--invalid", o->invalid, "Invalid cells or NaN/Inf values: error (default) or warn")
      ->check(CLI::IsMember({"error", "warn"}));
  addReadLimitOptions(*cmd);
  cmd->callback([o] { run(*o); });
}

}  // namespace vrf::app
