// `vrf generate FLOW -o FILE.vtu`: an analytic flow (docs/model.md §4) sampled on its mesh and
// streamed into a .vtu file, in bounded memory whatever the resolution.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "vrf/core/error.h"
#include "vrf/gen/generator.h"

namespace vrf::app {
namespace {

struct GenerateCommandOptions {
  std::string flow;
  std::string output;
  std::string resolution;
  double jitter = 0.0;
  std::uint64_t seed = 1;
  std::string precision = "float32";
  bool gradient = false;
  bool noCompress = false;
  std::vector<std::string> parameters;
};

/// The --help footer: every flow with its domain and parameters (defaults in brackets).
std::string flowHelp() {
  std::string text = "Flows (FLOW) and their parameters (--param NAME=VALUE, default in brackets):\n";
  for (const gen::FlowInfo& f : gen::flowCatalog()) {
    text += "  " + f.name + ": " + f.summary + "\n      mesh: " + f.domain + "\n";
    for (const gen::FlowParameterInfo& p : f.parameters)
      text += "      " + p.name + " [" + p.defaultValue + "]" + (p.meaning.empty() ? "" : " " + p.meaning) + "\n";
  }
  text += "  taylor-couette: alias of wavy-vortex with its defaults (the built-in Taylor-Couette scene)\n";
  text += "Arrays: 'velocity' (3 components); with --gradient also 'velocity_gradient_exact' "
          "(9, row-major J_ij = du_i/dx_j). Fields are evaluated at the stored (rounded) node coordinates.";
  return text;
}

gen::FlowParameters parseParameters(const std::vector<std::string>& items) {
  gen::FlowParameters out;
  for (const std::string& item : items) {
    const std::size_t equals = item.find('=');
    if (equals == std::string::npos || equals == 0)
      throwInputError("--param", "", "expected NAME=VALUE, got '" + item + "'");
    const std::string name = item.substr(0, equals);
    if (!out.emplace(name, item.substr(equals + 1)).second)
      throwInputError("--param", "", "parameter '" + name + "' given twice");
  }
  return out;
}

void runGenerate(const GenerateCommandOptions& cli) {
  gen::GenerateOptions options;
  options.flow = cli.flow;
  options.parameters = parseParameters(cli.parameters);
  options.jitter = cli.jitter;
  options.seed = cli.seed;
  options.precision = gen::parsePrecision(cli.precision);
  options.gradient = cli.gradient;
  const std::filesystem::path output(cli.output);
  if (output.extension() != ".vtu") throwInputError(cli.output, "", "the output file must end in .vtu");
  if (!cli.resolution.empty()) {
    // The defaults that "N" scales come from the flow's domain.
    const auto flow = gen::makeFlow(options.flow, options.parameters);
    options.resolution = gen::parseResolution(cli.resolution, flow->domain().resolution);
  }
  const gen::Dataset dataset(options);
  io::VtuWriteOptions write;
  write.compress = !cli.noCompress;
  io::writeVtu(dataset.describe(), output, write);
  std::printf("wrote %s: flow %s, %llu points, %llu cells\n", cli.output.c_str(), cli.flow.c_str(),
              static_cast<unsigned long long>(dataset.shape().nodeCount()),
              static_cast<unsigned long long>(dataset.shape().cellCount()));
}

}  // namespace

void registerGenerateCommand(CLI::App& app) {
  auto options = std::make_shared<GenerateCommandOptions>();
  CLI::App* cmd = app.add_subcommand("generate", "Write an analytic flow with exact velocity (and gradient) as .vtu");
  cmd->add_option("flow", options->flow, "Flow name (see below)")->required();
  cmd->add_option("-o,--output", options->output, "Output file (.vtu), written atomically")->required();
  cmd->add_option("--resolution", options->resolution,
                  "Cells per logical axis: NX,NY,NZ, or N to scale the flow's default so its first axis has N");
  cmd->add_option("--jitter", options->jitter,
                  "Move interior nodes randomly by up to this fraction of the local cell size, 0..0.15 [0]");
  cmd->add_option("--seed", options->seed, "Jitter seed; the same seed gives the same mesh [1]");
  cmd->add_option("--precision", options->precision, "float32 or float64, for points and fields [float32]");
  cmd->add_flag("--gradient", options->gradient, "Add the exact gradient as 'velocity_gradient_exact'");
  cmd->add_option("--param", options->parameters, "Flow parameter NAME=VALUE (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_flag("--no-compress", options->noCompress, "Write raw blocks instead of zlib-compressed ones");
  cmd->footer(flowHelp());
  cmd->callback([options] { runGenerate(*options); });
}

}  // namespace vrf::app
