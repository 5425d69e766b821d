#include "vrf/io/time_series.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <pugixml.hpp>
#include <system_error>

#include "vtk_xml_root.h"
#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/listed_file.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/json/strict_parser.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;

/// Quoted for a one-line message whatever bytes the name holds.
std::string quotedName(std::string_view name) {
  std::string quoted(1, '\'');  // appended, not "'" + ...: GCC 12 warns falsely (-Wrestrict) on that form
  quoted += json::printable(name);
  quoted += '\'';
  return quoted;
}

/// Checks one entry's name and time and appends it; `place` names the entry in errors.
void addEntry(std::vector<TimeSeriesEntry>& entries, const fs::path& path, std::string_view name, double time,
              const std::string& place, bool allowOutsideFiles) {
  const std::string source = path.string();
  if (name.empty()) throwInputError(source, place, "missing file name");
  if (name.find('\0') != std::string_view::npos)
    throwInputError(source, place, "file " + quotedName(name) + ": the name holds a NUL character");
  if (!std::isfinite(time)) throwInputError(source, place, "the time is not a finite number");
  const ListedFile listed = resolveListedFile(path, name);
  if (listed.outside && !allowOutsideFiles)
    throwInputError(source, place,
                    "file " + quotedName(name) +
                        ": leaves the folder of the collection; its files must lie in it or below it "
                        "(--allow-outside-pieces follows such paths)");
  entries.push_back({listed.path, std::string(name), time, place});
}

/// A time as a .pvd writes it: the whole attribute one decimal number.
std::optional<double> parseTime(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

std::vector<TimeSeriesEntry> parsePvd(std::string_view bytes, const fs::path& path, bool allowOutsideFiles) {
  const std::string source = path.string();
  pugi::xml_document document;
  const pugi::xml_node collection = xml::loadVtkXmlRoot(document, bytes, source, "Collection");
  std::vector<TimeSeriesEntry> entries;
  std::vector<std::string> parts;  // per entry: its part= value, to find a timestep split into parts
  std::size_t index = 0;
  for (pugi::xml_node dataSet : collection.children("DataSet")) {
    const std::string place = "DataSet " + std::to_string(index++) + " (" + xml::lineOf(bytes, dataSet.offset_debug()) + ")";
    const pugi::xml_attribute timestep = dataSet.attribute("timestep");
    if (!timestep) throwInputError(source, place, "missing timestep");
    const std::optional<double> time = parseTime(timestep.value());
    if (!time) throwInputError(source, place, "timestep " + quotedName(timestep.value()) + " is not a number");
    addEntry(entries, path, dataSet.attribute("file").value(), *time, place, allowOutsideFiles);
    parts.emplace_back(dataSet.attribute("part").value());
  }
  // ParaView's parts are pieces of one timestep, shown together; vrf renders one file per frame,
  // so a timestep in parts would come out as flickering frames of half meshes: refused.
  for (std::size_t i = 0; i < entries.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (entries[j].time == entries[i].time && parts[j] != parts[i])
        throwInputError(source, entries[i].place,
                        "part " + quotedName(parts[i]) + " of the timestep of " + entries[j].place +
                            " (part " + quotedName(parts[j]) +
                            "): timesteps split into parts are not supported; merge the parts into one "
                            "file (.pvtu or .vtm)");
  return entries;
}

std::vector<TimeSeriesEntry> parseSeriesJson(std::string_view bytes, const fs::path& path, bool allowOutsideFiles) {
  const std::string source = path.string();
  const json::Json document = json::parseStrict(bytes, source);
  if (!document.is_object()) throwInputError(source, "", "a .series file must be a JSON object");
  if (const auto version = document.find("file-series-version"); version != document.end()) {
    if (!version->is_string() || version->get<std::string>() != "1.0")
      throwInputError(source, "file-series-version", "must be \"1.0\" (the only version ParaView writes)");
  }
  const auto files = document.find("files");
  if (files == document.end()) throwInputError(source, "files", "missing");
  if (!files->is_array()) throwInputError(source, "files", "must be an array of {\"name\", \"time\"} objects");
  std::vector<TimeSeriesEntry> entries;
  for (std::size_t i = 0; i < files->size(); ++i) {
    const json::Json& entry = (*files)[i];
    const std::string place = "files[" + std::to_string(i) + "]";
    if (!entry.is_object()) throwInputError(source, place, "must be an object {\"name\": ..., \"time\": ...}");
    const auto name = entry.find("name");
    const std::string* nameText = name == entry.end() ? nullptr : name->get_ptr<const std::string*>();
    if (!nameText) throwInputError(source, place, "\"name\" must be a string");
    const auto time = entry.find("time");
    if (time == entry.end() || !time->is_number()) throwInputError(source, place, "\"time\" must be a number");
    addEntry(entries, path, *nameText, time->get<double>(), place, allowOutsideFiles);
  }
  return entries;
}

}  // namespace

bool isTimeSeriesPath(const fs::path& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".pvd" || ext == ".series";
}

std::vector<TimeSeriesEntry> parseTimeSeries(std::string_view bytes, const fs::path& path, bool allowOutsideFiles) {
  if (!isTimeSeriesPath(path))
    throwInputError(path.string(), "", "not a time series (expected .pvd or .series)");
  std::vector<TimeSeriesEntry> entries = lowerExtension(path) == ".pvd" ? parsePvd(bytes, path, allowOutsideFiles)
                                                                        : parseSeriesJson(bytes, path, allowOutsideFiles);
  if (entries.empty())
    throwInputError(path.string(), lowerExtension(path) == ".pvd" ? "Collection" : "files", "lists no files");
  std::stable_sort(entries.begin(), entries.end(),
                   [](const TimeSeriesEntry& a, const TimeSeriesEntry& b) { return a.time < b.time; });
  return entries;
}

std::vector<TimeSeriesEntry> readTimeSeries(const fs::path& path, const ReadLimits& limits) {
  const std::string bytes = readInputFile(path);
  std::vector<TimeSeriesEntry> entries = parseTimeSeries(bytes, path, limits.allowOutsidePieces);
  for (const TimeSeriesEntry& entry : entries) {
    const std::string what = "file " + quotedName(entry.name) + ": ";
    std::error_code error;
    const fs::file_status status = fs::status(entry.file, error);
    if (status.type() == fs::file_type::not_found) throwInputError(path.string(), entry.place, what + "not found");
    if (error) throwInputError(path.string(), entry.place, what + "cannot be read (" + error.message() + ")");
    if (status.type() != fs::file_type::regular)
      throwInputError(path.string(), entry.place, what + "not a regular file; inputs must be regular files");
    if (isTimeSeriesPath(entry.file))
      throwInputError(path.string(), entry.place, what + "is itself a time series; a collection must name mesh files");
  }
  return entries;
}

}  // namespace vrf::io
