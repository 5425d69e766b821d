// The Python module `vrf`: meshes as NumPy views, rendering into NumPy arrays, the derive
// pipeline and image comparison, all through the C++ API the CLI uses (io::readMesh,
// render::parseScene and render::MeshFrames, orientation::deriveMesh, image::compareImages), so
// that validation, defaults and error messages are the CLI's. vrf::InputError becomes
// vrf.InputError (a ValueError) with the CLI's one-line message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/image/exr.h"
#include "vrf/image/image.h"
#include "vrf/image/image_compare.h"
#include "vrf/image/image_file.h"
#include "vrf/image/png.h"
#include "vrf/image/preview.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/mesh/mesh_builder.h"
#include "vrf/mesh/mesh_validation.h"
#include "vrf/mesh/vtk_cell_type.h"
#include "vrf/orientation/derive_pipeline.h"
#include "vrf/render/mesh_frames.h"
#include "vrf/render/scene.h"
#include "vrf/render/scene_input.h"
#include "vrf/render/stored_steps.h"

namespace py = pybind11;

namespace {

/// The name meshes built from NumPy arrays go by in error messages.
constexpr const char* kArraySource = "vrf.Mesh";

/// A mesh shared between Python objects: the Mesh and every NumPy view of its data keep it alive.
struct PyMesh {
  vrf::mesh::HexMesh mesh;
  std::string source;                 ///< The file it came from, or kArraySource.
  std::string format;                 ///< The file format ("vtu", ...), empty for built meshes.
  std::vector<std::string> warnings;  ///< Validation warnings under invalid="warn".
};

vrf::mesh::ValidationPolicy validationPolicy(const std::string& invalid) {
  if (invalid == "error") return vrf::mesh::ValidationPolicy::Error;
  if (invalid == "warn") return vrf::mesh::ValidationPolicy::Warn;
  vrf::throwInputError("vrf", "invalid", "'" + invalid + "' is neither 'error' nor 'warn'");
}

std::string shapeText(const py::array& array) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < array.ndim(); ++d) text += (d ? ", " : "") + std::to_string(array.shape(d));
  return text + (array.ndim() == 1 ? ",)" : ")");
}

/// A read-only NumPy view of `count` x `components` values at `data`, owned by `owner`. A mesh is
/// validated once, when read or built, and rendering releases the GIL while reading it: the views
/// must not change it.
template <typename T>
py::array readOnlyView(const T* data, std::size_t count, int components, const py::object& owner) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(sizeof(T)) * components};
  if (components != 1) {
    shape.push_back(components);
    strides.push_back(static_cast<py::ssize_t>(sizeof(T)));
  }
  py::array view(py::dtype::of<T>(), shape, strides, data, owner);
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

py::dict fieldViews(const vrf::mesh::FieldSet& fields, const py::object& owner) {
  py::dict views;
  for (const vrf::mesh::DataArray& array : fields.arrays())
    views[py::str(array.name)] = readOnlyView(array.values.data(), array.tuples(), array.components, owner);
  return views;
}

/// `value` as float32 DataArrays named by the dict's keys, `tuples` tuples each.
void addArrays(vrf::mesh::FieldSet& fields, const py::dict& arrays, const char* place) {
  for (const auto& [key, value] : arrays) {
    const std::string name = py::cast<std::string>(key);
    const auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(value);
    if (!values || values.ndim() < 1 || values.ndim() > 2)
      vrf::throwInputError(kArraySource, std::string(place) + "[" + name + "]",
                           "must be a 1- or 2-dimensional numeric array");
    vrf::mesh::DataArray array;
    array.name = name;
    array.components = values.ndim() == 1 ? 1 : static_cast<int>(values.shape(1));
    if (array.components < 1)
      vrf::throwInputError(kArraySource, std::string(place) + "[" + name + "]", "has no components");
    array.values.assign(values.data(), values.data() + values.size());
    fields.add(std::move(array));
  }
}

/// Builds a mesh from NumPy arrays: points (N, 3), cells (M, 8) of node ids in VTK_HEXAHEDRON
/// order, point and cell arrays (N or M tuples), through MeshBuilder and validation like a reader.
std::shared_ptr<PyMesh> buildMesh(const py::array& points, const py::array& cells, const py::dict& pointData,
                                  const py::dict& cellData, const std::string& invalid) {
  const vrf::mesh::ValidationPolicy policy = validationPolicy(invalid);
  if (points.ndim() != 2 || points.shape(1) != 3)
    vrf::throwInputError(kArraySource, "points", "has shape " + shapeText(points) + ", expected (N, 3)");
  if (cells.ndim() != 2 || cells.shape(1) != 8)
    vrf::throwInputError(kArraySource, "cells", "has shape " + shapeText(cells) + ", expected (M, 8)");
  const char kind = cells.dtype().kind();
  if (cells.size() > 0 && kind != 'i' && kind != 'u')
    vrf::throwInputError(kArraySource, "cells", "must hold integer node ids");
  const auto xyz = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(points);
  const auto ids = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(cells);
  if (!xyz || !ids) throw py::error_already_set();

  vrf::mesh::MeshBuilder builder(kArraySource);
  std::vector<vrf::Vec3f> coordinates(static_cast<std::size_t>(xyz.shape(0)));
  for (std::size_t i = 0; i < coordinates.size(); ++i)
    coordinates[i] = vrf::Vec3f(xyz.data()[3 * i], xyz.data()[3 * i + 1], xyz.data()[3 * i + 2]);
  builder.setPoints(std::move(coordinates));
  const auto cellCount = static_cast<std::uint64_t>(ids.shape(0));
  builder.reserveCells(cellCount);
  for (std::uint64_t c = 0; c < cellCount; ++c)
    builder.addCell(c, static_cast<int>(vrf::mesh::VtkCellType::Hexahedron),
                    std::span<const std::int64_t>(ids.data() + 8 * c, 8));
  addArrays(builder.pointData(), pointData, "point_data");
  addArrays(builder.cellData(), cellData, "cell_data");

  auto result = std::make_shared<PyMesh>();
  result->mesh = builder.finish();
  result->source = kArraySource;
  result->warnings = vrf::mesh::enforceValidation(vrf::mesh::validateMesh(result->mesh), policy, kArraySource);
  return result;
}

std::shared_ptr<PyMesh> readMesh(const std::filesystem::path& path, const std::string& invalid) {
  const vrf::mesh::ValidationPolicy policy = validationPolicy(invalid);
  auto result = std::make_shared<PyMesh>();
  {
    py::gil_scoped_release release;
    vrf::io::LoadedMesh loaded = vrf::io::readMesh(path, {policy});
    result->mesh = std::move(loaded.mesh);
    result->format = std::move(loaded.format);
    result->warnings = std::move(loaded.warnings);
  }
  result->source = path.string();
  return result;
}

/// A Mesh argument, or a path (str or os.PathLike) read with readMesh.
std::shared_ptr<PyMesh> meshArgument(const py::object& meshOrPath, const std::string& invalid) {
  if (py::isinstance<PyMesh>(meshOrPath)) return py::cast<std::shared_ptr<PyMesh>>(meshOrPath);
  const py::object path = py::module_::import("os").attr("fspath")(meshOrPath);
  return readMesh(py::cast<std::string>(path), invalid);
}

/// The scene dict as JSON, parsed by render::parseScene: one place validates every key. A mesh
/// given beside the scene replaces the scene's input file or generator; `inputFile` names it
/// (the file read, or the Mesh's source), and the input's other keys (velocity_array, ...) stay.
vrf::render::SceneDesc sceneArgument(const py::object& scene, const std::optional<std::string>& inputFile) {
  py::dict root;
  if (!scene.is_none()) {
    if (!py::isinstance<py::dict>(scene))
      vrf::throwInputError("scene", "", "must be a dict with the keys of a scene file (docs/scene.md)");
    root = py::reinterpret_borrow<py::dict>(scene).attr("copy")();
  }
  if (inputFile) {
    py::dict input;
    if (root.contains("input") && py::isinstance<py::dict>(root["input"]))
      input = root["input"].attr("copy")();
    if (input.contains("generator")) input.attr("pop")("generator");
    input["file"] = *inputFile;
    root["input"] = input;
  }
  std::string text;
  try {
    text = py::cast<std::string>(py::module_::import("json").attr("dumps")(root, py::arg("allow_nan") = false));
  } catch (py::error_already_set& error) {
    // A NaN or infinity (JSON has none), or a value that is not JSON (a set, an object).
    if (!error.matches(PyExc_ValueError) && !error.matches(PyExc_TypeError)) throw;
    vrf::throwInputError("scene", "", std::string("is not JSON: ") + error.value().attr("__str__")().cast<std::string>());
  }
  return vrf::render::parseScene(text, "scene");
}

py::dict cameraDict(const vrf::render::CameraDesc& c) {
  const auto v = [](const vrf::Vec3d& x) { return py::make_tuple(x.x(), x.y(), x.z()); };
  py::dict d;
  d["position"] = v(c.position);
  d["focal_point"] = v(c.focalPoint);
  d["view_up"] = v(c.viewUp);
  d["view_angle"] = c.viewAngle;
  d["parallel_scale"] = c.parallelScale;
  d["projection"] = c.projection == vrf::render::Projection::Perspective ? "perspective" : "orthographic";
  return d;
}

/// The image as a dict: "rgba" (H, W, 4) float32 when it has R, G, B (A = 1 where absent), and
/// every other channel ("depth", "samples", ...) as (H, W) float32.
py::dict imageArrays(const vrf::image::Image& img) {
  py::dict out;
  const auto h = static_cast<py::ssize_t>(img.height()), w = static_cast<py::ssize_t>(img.width());
  const int r = img.findChannel("R"), g = img.findChannel("G"), b = img.findChannel("B"), a = img.findChannel("A");
  if (r >= 0 && g >= 0 && b >= 0) {
    py::array_t<float> rgba({h, w, py::ssize_t{4}});
    float* out4 = rgba.mutable_data();
    const std::array<int, 4> channels{r, g, b, a};
    for (std::size_t p = 0; p < img.pixelCount(); ++p)
      for (std::size_t c = 0; c < 4; ++c)
        out4[4 * p + c] = channels[c] >= 0 ? img.plane(channels[c])[p] : 1.0f;
    out["rgba"] = rgba;
  }
  for (int c = 0; c < img.channelCount(); ++c) {
    const std::string& name = img.channelNames()[static_cast<std::size_t>(c)];
    if (c == r || c == g || c == b || c == a) continue;
    py::array_t<float> plane({h, w});
    std::copy(img.plane(c).begin(), img.plane(c).end(), plane.mutable_data());
    out[py::str(name)] = plane;
  }
  return out;
}

/// An image argument: a path, a dict with "rgba" (a render result), or an (H, W, 3|4) array of
/// linear premultiplied colour. `source` names it in errors.
struct ImageArgument {
  vrf::image::Image image;
  vrf::image::SampleEncoding encoding = vrf::image::SampleEncoding::LinearPremultiplied;
  std::string source;
};

ImageArgument imageArgument(const py::object& value, const char* name) {
  ImageArgument result;
  result.source = name;
  py::object array = value;
  if (py::isinstance<py::dict>(value)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(value);
    if (!d.contains("rgba")) vrf::throwInputError(name, "", "the dict has no \"rgba\" array");
    array = d["rgba"];
  } else if (py::isinstance<py::str>(value) || py::hasattr(value, "__fspath__")) {
    result.source = py::cast<std::string>(py::module_::import("os").attr("fspath")(value));
    result.image = vrf::image::readImageFile(result.source);
    result.encoding = vrf::image::fileSampleEncoding(result.source);
    return result;
  }
  const auto pixels = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!pixels || pixels.ndim() != 3 || (pixels.shape(2) != 3 && pixels.shape(2) != 4))
    vrf::throwInputError(name, "", "expected an image path, a render result or an (H, W, 3 or 4) array");
  const int channels = static_cast<int>(pixels.shape(2));
  vrf::image::requireSaneImageSize(name, pixels.shape(1), pixels.shape(0), channels);
  result.image = vrf::image::Image(static_cast<int>(pixels.shape(1)), static_cast<int>(pixels.shape(0)),
                                   channels == 4 ? vrf::image::kRgbaChannels
                                                 : std::vector<std::string>{"R", "G", "B"});
  for (std::size_t p = 0; p < result.image.pixelCount(); ++p)
    for (int c = 0; c < channels; ++c)
      result.image.plane(c)[p] = pixels.data()[p * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)];
  return result;
}

py::object render(const py::object& meshOrPath, const py::object& sceneValue, std::optional<int> threads,
                  const std::string& invalid) {
  const vrf::mesh::ValidationPolicy policy = validationPolicy(invalid);
  // A path goes in as the scene's input file and is read as `vrf render --input` reads it.
  std::shared_ptr<PyMesh> mesh;
  std::optional<std::string> inputFile;
  if (py::isinstance<PyMesh>(meshOrPath)) {
    mesh = py::cast<std::shared_ptr<PyMesh>>(meshOrPath);
    inputFile = mesh->source;
  } else if (!meshOrPath.is_none()) {
    inputFile = py::cast<std::string>(py::module_::import("os").attr("fspath")(meshOrPath));
  }
  const vrf::render::SceneDesc scene = sceneArgument(sceneValue, inputFile);
  const int threadCount = threads ? *threads : scene.threads;
  if (threadCount < 0) vrf::throwInputError("vrf.render", "threads", "must be 0 (all cores) or more");

  std::vector<vrf::image::Image> images;
  std::vector<vrf::render::CameraDesc> cameras;
  std::vector<vrf::render::FrameStats> stats;
  std::vector<std::string> warnings;
  // A file storing several time steps renders as `vrf render --input` renders it: one frame per
  // step in time order, every frame through the first one's camera (render/stored_steps.h).
  const std::optional<vrf::render::StoredStepsInput> stored =
      mesh ? std::nullopt : vrf::render::findStoredSteps(scene, ".");
  {
    py::gil_scoped_release release;
    vrf::runWithThreads(threadCount, [&] {
      if (stored) {
        vrf::render::SceneDesc stepScene = scene;
        for (const std::size_t step : stored->steps) {
          vrf::io::LoadedMesh loaded =
              vrf::io::readMesh(stored->file, {policy, vrf::io::defaultReadLimits(), step});
          warnings.insert(warnings.end(), loaded.warnings.begin(), loaded.warnings.end());
          const vrf::render::MeshFrames frames(loaded.mesh, stepScene, stored->file.string());
          stats.emplace_back();
          images.push_back(frames.render(0, stats.back()));
          cameras.push_back(frames.camera(0));
          stepScene.camera = vrf::render::CameraSettings{cameras.front(), false};
        }
        return;
      }
      vrf::render::SceneInputMesh input;
      if (!mesh) input = vrf::render::loadSceneInput(scene, ".", policy);
      warnings = input.warnings;
      const vrf::render::MeshFrames frames(mesh ? mesh->mesh : input.mesh, scene, mesh ? mesh->source : input.source);
      for (int frame = 0; frame < frames.frameCount(); ++frame) {
        stats.emplace_back();
        images.push_back(frames.render(frame, stats.back()));
        cameras.push_back(frames.camera(frame));
      }
    });
  }
  // Validation warnings (invalid="warn") of a mesh read here, as `vrf render` prints them.
  for (const std::string& warning : warnings) py::module_::import("warnings").attr("warn")("vrf: " + warning);
  py::list results;
  for (std::size_t f = 0; f < images.size(); ++f) {
    py::dict result = imageArrays(images[f]);
    result["camera"] = cameraDict(cameras[f]);
    py::dict counters;
    counters["intervals"] = stats[f].traversal.intervals;
    counters["samples"] = stats[f].samples;
    counters["newton_failures"] = stats[f].newtonFailures;
    result["stats"] = counters;
    if (stored) result["time"] = stored->times[f];
    results.append(result);
  }
  if (scene.frames.orbitFrames > 1 || stored) return results;
  return results[0];
}

std::vector<double> numbers(const py::object& value, std::size_t count, const char* option) {
  const auto list = py::cast<std::vector<double>>(value);
  if (list.size() != count)
    vrf::throwInputError("vrf.derive", option,
                         "has " + std::to_string(list.size()) + " numbers, expected " + std::to_string(count));
  return list;
}

std::shared_ptr<PyMesh> derive(const py::object& meshOrPath, const std::string& method, const std::string& placement,
                               const std::string& solver, const std::string& derived, const std::string& velocityArray,
                               const std::string& gradientArray, const py::object& clipBox,
                               const std::vector<py::object>& clipPlanes, const py::object& threshold,
                               int thresholdComponent, std::optional<double> s0, std::optional<double> epsJ,
                               std::optional<double> tau, const std::string& invalid) {
  const std::shared_ptr<PyMesh> input = meshArgument(meshOrPath, invalid);
  vrf::orientation::DeriveOptions d;
  d.gradient.source = input->source;
  d.gradient.velocityArray = velocityArray;
  d.gradient.gradientArray = gradientArray;
  if (method != "tensor" && method != "eigen")
    vrf::throwInputError("vrf.derive", "method", "'" + method + "' is neither 'tensor' nor 'eigen'");
  if (placement != "sample" && placement != "node")
    vrf::throwInputError("vrf.derive", "placement", "'" + placement + "' is neither 'sample' nor 'node'");
  if (solver != "closed-form" && solver != "gsl")
    vrf::throwInputError("vrf.derive", "solver", "'" + solver + "' is neither 'closed-form' nor 'gsl'");
  d.orientation.method = method == "eigen" ? vrf::orientation::Method::Eigen : vrf::orientation::Method::Tensor;
  d.orientation.placement =
      placement == "node" ? vrf::orientation::Placement::Node : vrf::orientation::Placement::Sample;
  d.orientation.solver =
      solver == "gsl" ? vrf::orientation::EigenSolver::Gsl : vrf::orientation::EigenSolver::ClosedForm;
  if (epsJ) d.orientation.eigen.epsJ = *epsJ;
  if (tau) d.orientation.eigen.tau = *tau;
  d.scales.s0 = s0;
  d.derived = vrf::field::parseDerivedSelection(derived, "vrf.derive");
  if (!clipBox.is_none()) {
    const std::vector<double> b = numbers(clipBox, 6, "clip_box");
    d.box = vrf::orientation::ClipBox{vrf::Vec3d(b[0], b[1], b[2]), vrf::Vec3d(b[3], b[4], b[5])};
  }
  for (const py::object& plane : clipPlanes) {
    const std::vector<double> p = numbers(plane, 6, "clip_planes");
    d.planes.push_back({vrf::Vec3d(p[0], p[1], p[2]), vrf::Vec3d(p[3], p[4], p[5])});
  }
  if (!threshold.is_none()) {
    const auto t = py::cast<std::tuple<std::string, std::optional<double>, std::optional<double>>>(threshold);
    vrf::orientation::Threshold th;
    th.array = std::get<0>(t);
    th.component = thresholdComponent;
    if (std::get<1>(t)) th.lower = *std::get<1>(t);
    if (std::get<2>(t)) th.upper = *std::get<2>(t);
    d.threshold = th;
  }
  auto result = std::make_shared<PyMesh>();
  {
    py::gil_scoped_release release;
    result->mesh = vrf::orientation::deriveMesh(input->mesh, d).mesh;
  }
  result->source = input->source;
  return result;
}

vrf::image::AlphaMode alphaMode(const std::string& name) {
  if (name == "premultiplied") return vrf::image::AlphaMode::Premultiplied;
  if (name == "straight") return vrf::image::AlphaMode::Straight;
  if (name == "ignore") return vrf::image::AlphaMode::Ignore;
  if (name == "composite-black") return vrf::image::AlphaMode::CompositeBlack;
  vrf::throwInputError("vrf.compare", "alpha",
                       "'" + name + "' is not premultiplied, straight, ignore or composite-black");
}

py::dict compare(const py::object& aValue, const py::object& bValue, const std::string& space,
                 const std::string& alpha, double pixelThreshold) {
  if (space != "display" && space != "linear")
    vrf::throwInputError("vrf.compare", "space", "'" + space + "' is neither 'display' nor 'linear'");
  const vrf::image::CompareSpace compareSpace =
      space == "linear" ? vrf::image::CompareSpace::Linear : vrf::image::CompareSpace::Display;
  const ImageArgument a = imageArgument(aValue, "a"), b = imageArgument(bValue, "b");
  std::size_t nonFiniteA = 0, nonFiniteB = 0;
  const vrf::image::Image pa =
      vrf::image::prepareForComparison(a.image, a.encoding, compareSpace, alphaMode(alpha), a.source, &nonFiniteA);
  const vrf::image::Image pb =
      vrf::image::prepareForComparison(b.image, b.encoding, compareSpace, alphaMode(alpha), b.source, &nonFiniteB);
  if (pa.width() != pb.width() || pa.height() != pb.height())
    vrf::throwInputError(b.source, "size",
                         "is " + std::to_string(pb.width()) + " x " + std::to_string(pb.height()) + " but " +
                             a.source + " is " + std::to_string(pa.width()) + " x " + std::to_string(pa.height()));
  const vrf::image::CompareMetrics m = vrf::image::compareImages(pa, pb, pixelThreshold);
  py::dict out;
  out["width"] = m.width;
  out["height"] = m.height;
  out["channels"] = m.channels;
  out["mse"] = m.mse;
  out["rmse"] = m.rmse;
  out["psnr"] = m.psnr;
  out["ssim"] = m.ssim;
  out["ssim_window"] = m.ssimWindow;
  out["max_abs_difference"] = m.maxAbsDifference;
  out["pixel_threshold"] = m.pixelThreshold;
  out["pixels_over_threshold"] = m.pixelsOverThreshold;
  out["non_finite_samples"] = py::make_tuple(nonFiniteA, nonFiniteB);
  return out;
}

py::dict readImage(const std::filesystem::path& path) {
  vrf::image::ExrAttributes attributes;
  const vrf::image::Image img = vrf::image::readImageFile(path, &attributes);
  py::dict out = imageArrays(img);
  out["attributes"] = attributes;
  return out;
}

/// An image to write: a render result or an (H, W, 3|4) array, as linear premultiplied colour.
vrf::image::Image imageToWrite(const py::object& value) {
  if (py::isinstance<py::str>(value) || py::hasattr(value, "__fspath__"))
    vrf::throwInputError("image", "", "expected a render result or an (H, W, 3 or 4) array, not a path");
  return imageArgument(value, "image").image;
}

}  // namespace

PYBIND11_MODULE(vrf, m) {
  m.doc() = "vrf: virtual rheoscopic fluid rendering of unstructured hexahedral meshes";
  // vrf.InputError (a ValueError) and vrf.InternalError (a RuntimeError) carry the message the
  // CLI prints after "vrf: error: " / "vrf: internal error: ": one line, newlines made spaces.
  static const py::handle inputError = py::exception<vrf::InputError>(m, "InputError", PyExc_ValueError).release();
  static const py::handle internalError =
      py::exception<vrf::InternalError>(m, "InternalError", PyExc_RuntimeError).release();
  py::register_exception_translator([](std::exception_ptr error) {
    const auto oneLine = [](std::string message) {
      std::replace(message.begin(), message.end(), '\n', ' ');
      std::replace(message.begin(), message.end(), '\r', ' ');
      return message;
    };
    try {
      if (error) std::rethrow_exception(error);
    } catch (const vrf::InputError& e) {
      PyErr_SetString(inputError.ptr(), oneLine(e.what()).c_str());
    } catch (const vrf::InternalError& e) {
      PyErr_SetString(internalError.ptr(), oneLine(e.what()).c_str());
    }
  });

  py::class_<PyMesh, std::shared_ptr<PyMesh>>(m, "Mesh",
                                              "An unstructured hexahedral mesh (float32 points, uint32 cells "
                                              "in VTK_HEXAHEDRON order, named float32 point and cell arrays)")
      .def(py::init(&buildMesh), py::arg("points"), py::arg("cells"), py::arg("point_data") = py::dict(),
           py::arg("cell_data") = py::dict(), py::arg("invalid") = "error",
           "Builds a mesh from NumPy arrays: points (N, 3), cells (M, 8) node ids, point_data and cell_data "
           "dicts of (N,) / (N, C) and (M,) / (M, C) arrays; validated like a file (invalid='warn' keeps it)")
      .def_property_readonly(
          "points", [](const py::object& self) {
            const PyMesh& mesh = self.cast<const PyMesh&>();
            return readOnlyView(mesh.mesh.points.empty() ? nullptr : mesh.mesh.points.front().data(),
                                mesh.mesh.nodeCount(), 3, self);
          },
          "(N, 3) float32 view of the node coordinates (no copy; read-only)")
      .def_property_readonly(
          "cells", [](const py::object& self) {
            const PyMesh& mesh = self.cast<const PyMesh&>();
            return readOnlyView(mesh.mesh.cells.empty() ? nullptr : mesh.mesh.cells.front().data(),
                                mesh.mesh.cellCount(), 8, self);
          },
          "(M, 8) uint32 view of the cells' node ids (no copy; read-only)")
      .def_property_readonly(
          "point_data", [](const py::object& self) { return fieldViews(self.cast<const PyMesh&>().mesh.pointData, self); },
          "dict of the point arrays as float32 views, (N,) or (N, C) (no copies; read-only)")
      .def_property_readonly(
          "cell_data", [](const py::object& self) { return fieldViews(self.cast<const PyMesh&>().mesh.cellData, self); },
          "dict of the cell arrays as float32 views, (M,) or (M, C) (no copies; read-only)")
      .def_property_readonly("node_count", [](const PyMesh& mesh) { return mesh.mesh.nodeCount(); })
      .def_property_readonly("cell_count", [](const PyMesh& mesh) { return mesh.mesh.cellCount(); })
      .def_property_readonly("source", [](const PyMesh& mesh) { return mesh.source; })
      .def_property_readonly("format", [](const PyMesh& mesh) { return mesh.format; })
      .def_property_readonly("warnings", [](const PyMesh& mesh) { return mesh.warnings; })
      .def_property_readonly("bounds",
                             [](const PyMesh& mesh) -> py::object {
                               const vrf::Bounds3f b = mesh.mesh.bounds();
                               if (b.empty()) return py::none();
                               return py::make_tuple(py::make_tuple(b.lower.x(), b.lower.y(), b.lower.z()),
                                                     py::make_tuple(b.upper.x(), b.upper.y(), b.upper.z()));
                             })
      .def("__repr__", [](const PyMesh& mesh) {
        return "<vrf.Mesh " + std::to_string(mesh.mesh.nodeCount()) + " nodes, " +
               std::to_string(mesh.mesh.cellCount()) + " cells from " + mesh.source + ">";
      });

  m.def("read", &readMesh, py::arg("path"), py::arg("invalid") = "error",
        "Reads a .vtk, .vtu or .pvtu mesh and validates it (invalid='warn' keeps an invalid mesh)");
  m.def("render", &render, py::arg("mesh_or_path") = py::none(), py::arg("scene") = py::none(),
        py::kw_only(), py::arg("threads") = py::none(), py::arg("invalid") = "error",
        "Renders a Mesh, a mesh file, or (None) the scene's own input (relative paths from the current "
        "directory) with a scene dict (the keys of a scene file, docs/scene.md). Returns a dict: 'rgba' "
        "(H, W, 4) float32 premultiplied with the background applied, 'depth' / 'samples' (H, W) when the "
        "scene asks for them, 'camera' and 'stats'; a list of such dicts for an orbit (frames.orbit > 1) and for a file storing several time steps (EnSight "
        "time set, Exodus II, CGNS), one per step in time order with its 'time'. "
        "Nothing is written. threads: a TBB arena of that many threads (0 = all cores; default the scene's "
        "threads). The GIL is released while rendering.");
  m.def("derive", &derive, py::arg("mesh_or_path"), py::kw_only(), py::arg("method") = "tensor",
        py::arg("placement") = "sample", py::arg("solver") = "closed-form", py::arg("derived") = "",
        py::arg("velocity_array") = "", py::arg("gradient_array") = "", py::arg("clip_box") = py::none(),
        py::arg("clip_planes") = std::vector<py::object>{}, py::arg("threshold") = py::none(),
        py::arg("threshold_component") = -1, py::arg("s0") = py::none(), py::arg("eps_j") = py::none(),
        py::arg("tau") = py::none(), py::arg("invalid") = "error",
        "The `vrf derive` pipeline: returns a Mesh with velocity_gradient, vrf_normal, vrf_axis, vrf_case, "
        "vrf_weights and the derived arrays ('strain,vorticity,q,speed'); clip_box (x0,y0,z0,x1,y1,z1), "
        "clip_planes [(ox,oy,oz,nx,ny,nz), ...], threshold (name, lo or None, hi or None)");
  m.def("compare", &compare, py::arg("a"), py::arg("b"), py::kw_only(), py::arg("space") = "display",
        py::arg("alpha") = "composite-black", py::arg("pixel_threshold") = 1.0 / 255.0,
        "The `vrf compare` metrics between two images: paths (EXR, PNG, TIFF, PPM), render results or "
        "(H, W, 3|4) linear premultiplied arrays. Returns a dict (rmse, psnr, ssim, max_abs_difference, ...)");
  m.def("read_image", &readImage, py::arg("path"),
        "Reads an EXR, PNG, TIFF or PPM: a dict with 'rgba' (H, W, 4) float32, each other channel (H, W), "
        "and 'attributes' (the EXR header strings)");
  m.def(
      "write_exr",
      [](const std::filesystem::path& path, const py::object& image) { vrf::image::writeExr(imageToWrite(image), path); },
      py::arg("path"), py::arg("image"), "Writes a render result or an RGBA array as OpenEXR (float, atomically)");
  m.def(
      "write_png",
      [](const std::filesystem::path& path, const py::object& image, float exposure) {
        vrf::image::PreviewOptions options;
        options.exposure = exposure;
        vrf::image::writePngPreview(imageToWrite(image), path, options);
      },
      py::arg("path"), py::arg("image"), py::arg("exposure") = 0.0f,
      "Writes the sRGB PNG preview `vrf render` writes beside its EXR");
  m.def(
      "preview",
      [](const py::object& image, float exposure) {
        vrf::image::PreviewOptions options;
        options.exposure = exposure;
        const vrf::image::EncodedPreview p = vrf::image::encodePreview(imageToWrite(image), options);
        py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(p.height), static_cast<py::ssize_t>(p.width),
                                       static_cast<py::ssize_t>(p.channels)});
        std::transform(p.codes.begin(), p.codes.end(), out.mutable_data(),
                       [](std::uint16_t code) { return static_cast<std::uint8_t>(code); });
        return out;
      },
      py::arg("image"), py::arg("exposure") = 0.0f,
      "The 8-bit sRGB preview of the PNG as an (H, W, 3) uint8 array (for video encoders)");
  m.def(
      "default_scene",
      [] { return py::module_::import("json").attr("loads")(vrf::render::defaultSceneJson()); },
      "The built-in default scene (`vrf render --default-scene`) as a dict");
}
