// `vrf partition IN -o OUT.pvtu --pieces N [--no-global-ids]`: writes a mesh as a partitioned
// .pvtu with one .vtu per piece, the way parallel solvers write their output (pieces repeat the
// nodes on shared faces), for distributed reading by `mpirun ... vrf render`.
#include <CLI/CLI.hpp>

#include <limits>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "vrf/core/output_plan.h"
#include "vrf/io/mesh_files.h"
#include "read_limit_options.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_writer.h"

namespace vrf::app {
namespace {

struct PartitionOptions {
  std::string input;
  std::string output;
  int pieces = 2;
  bool noGlobalIds = false;
  bool noCompress = false;
};

void runPartition(const PartitionOptions& o) {
  OutputPlan plan;
  for (const std::filesystem::path& file : io::meshFiles(o.input)) plan.addInput(file);
  const io::LoadedMesh loaded = io::readMesh(o.input);
  io::PvtuWriteOptions options;
  options.pieces = o.pieces;
  options.globalIds = !o.noGlobalIds;
  options.vtu.compress = !o.noCompress;
  const auto pieces = io::writePvtu(loaded.mesh, o.output, options, plan);
  std::printf("wrote %s: %zu pieces, %zu cells, %s\n", o.output.c_str(), pieces.size(), loaded.mesh.cellCount(),
              options.globalIds ? "with GlobalNodeIds" : "without GlobalNodeIds (merge by coordinates)");
}

}  // namespace

void registerPartitionCommand(CLI::App& app) {
  auto options = std::make_shared<PartitionOptions>();
  CLI::App* cmd = app.add_subcommand("partition", "Write a mesh as a partitioned .pvtu (one .vtu per piece)");
  cmd->add_option("input", options->input, "Mesh file (.vtk/.vtu/.pvtu)")->required();
  cmd->add_option("-o,--output", options->output, "Output .pvtu; pieces are written beside it as STEM_i.vtu")->required();
  cmd->add_option("--pieces", options->pieces, "Number of pieces (contiguous ranges of cells)")->check(CLI::Range(1, std::numeric_limits<int>::max()));
  addReadLimitOptions(*cmd);
  cmd->add_flag("--no-global-ids", options->noGlobalIds, "Omit GlobalNodeIds (readers then merge nodes by coordinates)");
  cmd->add_flag("--no-compress", options->noCompress, "Write raw blocks instead of zlib-compressed ones");
  cmd->callback([options] { runPartition(*options); });
}

}  // namespace vrf::app
