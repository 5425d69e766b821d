// `vrf prepare IN -o OUT.vrfcache [--set key=value ...]`: computes what a render of IN computes
// before its first sample (mesh, face-neighbour table, velocity gradient) and stores it in one
// file that `vrf render --input OUT.vrfcache` maps instead (render/prepared_cache.h).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "read_limit_options.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/io/prepared_cache.h"
#include "vrf/io/read_limits.h"
#include "vrf/json/strict_parser.h"
#include "vrf/render/prepared_cache.h"
#include "vrf/render/scene.h"

namespace vrf::app {
namespace {

struct PrepareOptions {
  std::string input;
  std::string output;
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false;
  std::string invalid = "error";
};

void runPrepare(const PrepareOptions& o) {
  if (!io::isPreparedCachePath(o.output))
    throwInputError(o.output, "-o", "a prepared cache is named NAME.vrfcache (so that vrf render knows it)");
  if (const std::size_t bad = json::firstInvalidUtf8(o.input); bad != std::string::npos)
    throwInputError("vrf prepare", "IN", "byte " + std::to_string(bad + 1) + " of the path is not UTF-8: " + json::printable(o.input));
  const std::string text = "{\"input\": " + nlohmann::json(o.input).dump() + "}";
  const render::SceneDesc scene = render::parseScene(text, "command line", o.sets);
  ThreadLimit limit(o.threads);
  const render::PrepareReport report =
      render::prepareCache(scene, ".", o.output,
                           o.invalid == "warn" ? mesh::ValidationPolicy::Warn : mesh::ValidationPolicy::Error, o.quiet);
  if (!o.quiet)
    std::fprintf(stderr,
                 "vrf: prepared %zu cells, %zu nodes into %s (%s): load %.3f s, gradient %.3f s, face topology %.3f s, "
                 "write %.3f s, total %.3f s\n",
                 report.cells, report.nodes, o.output.c_str(), io::describeBytes(report.bytes).c_str(), report.load,
                 report.gradient, report.topology, report.write, report.total);
}

}  // namespace

void registerPrepareCommand(CLI::App& app) {
  auto options = std::make_shared<PrepareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "prepare", "Store a mesh with its face table and velocity gradient in a cache that vrf render maps (.vrfcache)");
  cmd->add_option("input", options->input, "Mesh file (any format vrf render reads; one time step)")->required();
  cmd->add_option("-o,--output", options->output, "The cache to write (NAME.vrfcache)")->required();
  cmd->add_option("--set", options->sets,
                  "A scene key that chooses the data, as for vrf render: input.velocity_array, "
                  "input.gradient_array, transfer_function.array (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--threads", options->threads, "TBB threads (0 = all cores)")->check(CLI::Range(0, 4096));
  cmd->add_flag("--quiet", options->quiet, "No progress and no summary on stderr");
  cmd->add_option("--invalid", options->invalid, "Invalid cells or NaN/Inf values: error (default) or warn")
      ->check(CLI::IsMember({"error", "warn"}));
  addReadLimitOptions(*cmd);
  cmd->callback([options] { runPrepare(*options); });
}

}  // namespace vrf::app
