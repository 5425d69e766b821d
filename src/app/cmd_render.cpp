// `vrf render [SCENE.json] [--input FILE] [--set key=value ...] [-o out.exr]`: renders a scene
// to OpenEXR (+ PNG preview). With no scene file, --input names the mesh and --set the rest;
// --default-scene renders the built-in default scene.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "read_limit_options.h"
#include "vrf/io/input_file.h"
#include "vrf/json/strict_parser.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/parallel/mpi_communicator.h"
#include "vrf/render/render_job.h"
#include "vrf/render/scene.h"

namespace vrf::app {
namespace {

struct RenderOptions {
  std::string scene;
  std::string input;
  std::vector<std::string> sets;
  std::string output;
  int threads = -1;
  bool quiet = false;
  bool defaultScene = false;
  std::string invalid = "error";
  std::string timings;
  std::string frames;
};

/// `path` as a JSON string for a scene override. Linux names are bytes, but a scene is JSON,
/// which is UTF-8 (and is copied into the EXR header): a name that is not is refused here, by
/// the option that gave it.
std::string jsonPath(const std::string& path, const std::string& option) {
  if (const std::size_t bad = json::firstInvalidUtf8(path); bad != std::string::npos)
    throwInputError("vrf render", option, "byte " + std::to_string(bad + 1) + " of the path is not UTF-8: " + json::printable(path));
  return nlohmann::json(path).dump();
}

void runRender(const RenderOptions& o) {
  std::string text, source;
  std::filesystem::path directory = ".";
  if (!o.scene.empty()) {
    text = io::readInputFile(o.scene);
    source = o.scene;
    directory = std::filesystem::path(o.scene).parent_path();
    if (directory.empty()) directory = ".";
  } else if (o.defaultScene) {
    text = render::defaultSceneJson();
    source = "default scene";
  } else if (!o.input.empty()) {
    text = "{\"input\": " + jsonPath(o.input, "--input") + "}";
    source = "command line";
  } else {
    throwInputError("vrf render", "", "give a scene file, --input FILE or --default-scene");
  }
  std::vector<std::string> overrides;
  // A path typed on the command line means the current directory, not the scene file's.
  if (!o.scene.empty() && !o.input.empty())
    overrides.push_back("input=" + jsonPath(std::filesystem::absolute(o.input).string(), "--input"));
  if (!o.output.empty()) overrides.push_back("output=" + jsonPath(o.output, "-o"));
  if (o.threads >= 0) overrides.push_back("threads=" + std::to_string(o.threads));
  if (!o.frames.empty()) overrides.push_back("frames.select=" + jsonPath(o.frames, "--frames"));
  overrides.insert(overrides.end(), o.sets.begin(), o.sets.end());
  const render::SceneDesc scene = render::parseScene(text, source, overrides);
  render::RenderJobOptions job;
  job.sceneDirectory = directory;
  job.quiet = o.quiet;
  job.validation = o.invalid == "warn" ? mesh::ValidationPolicy::Warn : mesh::ValidationPolicy::Error;
  job.timingsPath = o.timings;
  if (!o.scene.empty()) job.inputPaths.push_back(o.scene);
  const auto reportFiles = [&](const render::RenderReport& report) {
    if (!o.quiet)
      for (const auto& file : report.exrFiles) std::fprintf(stderr, "vrf: wrote %s\n", file.c_str());
  };
  render::checkJob(scene, parallel::launcherSize());
  if (!parallel::launchedByMpiRun()) {
    reportFiles(render::runRenderJob(scene, job));
    return;
  }
  // Under mpirun: every rank runs the job on its share; a failure on any rank ends all of them
  // with the message printed once (runWithMpi).
  int argc = 0;
  char** argv = nullptr;
  const int code = parallel::runWithMpi(argc, argv, [&](parallel::Communicator& communicator) {
    reportFiles(render::runRenderJob(scene, job, &communicator));
    return 0;
  });
  if (code != 0) std::exit(code);
}

/// Errors every rank finds alike before MPI starts (a bad scene) are printed by rank 0 only.
void runRenderOnce(const RenderOptions& o) {
  try {
    runRender(o);
  } catch (const InputError&) {
    if (parallel::launchedByMpiRun() && parallel::launcherRank() != 0) std::exit(1);
    throw;
  }
}

}  // namespace

void registerRenderCommand(CLI::App& app) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene to OpenEXR (+ PNG preview)");
  cmd->add_option("scene", options->scene, "Scene file (JSON; schema in docs/scene.md)");
  cmd->add_option("--input", options->input,
                  "Mesh file (.vtk/.vtu/.pvtu/.vtm, .case, .exo, .cgns, ...) or time series (.pvd, .vtk.series, "
                  ".vtu.series, .vtm.series); a file storing several time steps renders one frame per step; "
                  "replaces the scene's input");
  cmd->add_option("--frames", options->frames,
                  "Render only frames A:B[:S] of the sequence (Python slice: B exclusive, negative from the end; "
                  "A alone is one frame); sets frames.select");
  cmd->add_option("--set", options->sets, "Override a scene key: key=value (repeatable), e.g. --set model=eigen")
      ->allow_extra_args(false);
  cmd->add_option("-o,--output", options->output, "Output EXR path (PNG preview beside it)");
  cmd->add_option("--threads", options->threads, "TBB threads (0 = all cores)")->check(CLI::Range(0, 4096));
  cmd->add_flag("--quiet", options->quiet, "No progress and no timing summary on stderr");
  cmd->add_flag("--default-scene", options->defaultScene, "Render the built-in default scene");
  cmd->add_option("--invalid", options->invalid, "Invalid cells or NaN/Inf values: error (default) or warn")
      ->check(CLI::IsMember({"error", "warn"}));
  cmd->add_option("--timings", options->timings,
                  "Write the phase times, per-rank peak memory and bytes sent as JSON here (rank 0)");
  addReadLimitOptions(*cmd);
  cmd->callback([options] { runRenderOnce(*options); });
}

}  // namespace vrf::app
