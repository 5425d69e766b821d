// `vrf camera convert IN --from visit|paraview|vrf --to visit|paraview|vrf [-o OUT] [--format F]`:
// converts a camera between VisIt's View3DAttributes (JSON with the Python field names, or a
// .session XML file), ParaView's camera (pvpython property JSON, or a .pvcc file) and a vrf
// scene-file "camera" object. The conventions are in vrf/interchange/camera_exchange.h. The output
// format is --format, else taken from OUT's extension (.py: a VisIt or pvpython script, .pvcc:
// ParaView camera configuration), else JSON; without -o it goes to stdout.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/interchange/camera_exchange.h"
#include "vrf/io/input_file.h"

namespace vrf::app {
namespace {

struct CameraOptions {
  std::string input;
  std::string from;
  std::string to;
  std::string output;
  std::string format;
};

std::string outputFormat(const CameraOptions& o) {
  std::string format = o.format;
  if (format.empty()) {
    const std::string ext = std::filesystem::path(o.output).extension().string();
    format = ext == ".py" ? "python" : ext == ".pvcc" ? "pvcc" : "json";
  }
  if (format == "pvcc" && o.to != "paraview")
    throwInputError("--format", format, "pvcc is a ParaView format (use --to paraview)");
  if (format == "python" && o.to == "vrf")
    throwInputError("--format", format, "a vrf camera is written as JSON");
  return format;
}

void runConvert(const CameraOptions& o) {
  const std::string format = outputFormat(o);
  const std::string text = io::readInputFile(o.input);  // a FIFO would block forever
  render::CameraDesc desc;
  interchange::VisItView3D visitIn;
  if (o.from == "visit") {
    visitIn = interchange::parseVisItView(text, o.input);
    desc = interchange::toCameraDesc(visitIn, o.input);
  } else if (o.from == "paraview") {
    desc = interchange::toCameraDesc(interchange::parseParaViewCamera(text, o.input), o.input);
  } else {
    desc = interchange::parseVrfCamera(text, o.input);
  }
  try {
    render::Camera check(desc, 1, 1);  // the same checks a render would make
  } catch (const InputError& e) {
    throwInputError(o.input, "converted camera", e.what());
  }

  std::string out;
  if (o.to == "visit") {
    // VisIt to VisIt keeps the fields vrf has no use for (clip planes, zoom, ...).
    const interchange::VisItView3D view = interchange::toVisItView(desc, o.from == "visit" ? &visitIn : nullptr);
    out = format == "python" ? interchange::visItViewPython(view) : interchange::visItViewJson(view);
  } else if (o.to == "paraview") {
    const interchange::ParaViewCamera camera = interchange::toParaViewCamera(desc);
    out = format == "python" ? interchange::paraViewCameraPython(camera)
          : format == "pvcc" ? interchange::paraViewCameraPvcc(camera)
                             : interchange::paraViewCameraJson(camera);
  } else {
    out = interchange::vrfCameraJson(desc);
  }
  if (o.output.empty()) {
    std::cout << out;
    std::cout.flush();
    return;
  }
  AtomicOutputFile file(o.output);
  file.write(out);
  file.commit();
}

}  // namespace

void registerCameraCommand(CLI::App& app) {
  CLI::App* camera = app.add_subcommand("camera", "Camera exchange with VisIt and ParaView");
  camera->require_subcommand(1);
  auto options = std::make_shared<CameraOptions>();
  CLI::App* convert = camera->add_subcommand(
      "convert", "Convert a camera between VisIt (JSON / .session), ParaView (JSON / .pvcc) and vrf (scene camera JSON)");
  const auto kinds = CLI::IsMember({"visit", "paraview", "vrf"});
  convert->add_option("input", options->input, "Camera file")->required();
  convert->add_option("--from", options->from, "visit, paraview or vrf")->required()->check(kinds);
  convert->add_option("--to", options->to, "visit, paraview or vrf")->required()->check(kinds);
  convert->add_option("-o,--output", options->output, "Output file (default: stdout)");
  convert->add_option("--format", options->format,
                      "json, python (VisIt CLI / pvpython script) or pvcc (ParaView); default from -o's extension")
      ->check(CLI::IsMember({"json", "python", "pvcc"}));
  convert->callback([options] { runConvert(*options); });
}

}  // namespace vrf::app
