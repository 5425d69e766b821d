// Time-series collections (io/time_series.h): the files a .pvd or .series names, in time order,
// checked for the same path policy as .pvtu pieces, and every defect a one-line InputError that
// names the collection and the entry. Expected values come from the files ParaView's PVD writer
// and OpenFOAM's foamToVTK wrote (tests/data/real/pvd, tests/data/openfoam) and from the formula
// make_pvd_fixture.py wrote.
#include "vrf/io/time_series.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <string>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/io/mesh_reader.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(VRF_TEST_SOURCE_DIR) / "data";

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// The message of the InputError `f` throws ("" and a test failure if it throws none).
std::string errorOf(const std::function<void()>& body) { return test::oneLineInputErrorOf(body); }

TEST(TimeSeries, ReadsTheParaViewPvdInTimeOrderWithItsFields) {
  const fs::path pvd = kData / "real/pvd/box_series.pvd";
  const std::vector<TimeSeriesEntry> entries = readTimeSeries(pvd);
  ASSERT_EQ(entries.size(), 3u);
  const double times[] = {0.0, 0.5, 1.25};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(entries[i].time, times[i]);
    EXPECT_EQ(entries[i].file, (kData / "real/pvd/box_series" / ("box_series_0_" + std::to_string(i) + ".vtu")).lexically_normal());
    // ParaView wrote velocity = (1 + t) (-y, x, 0.25) at each node (make_pvd_fixture.py).
    const LoadedMesh loaded = readMesh(entries[i].file);
    ASSERT_EQ(loaded.mesh.cellCount(), 4u);
    ASSERT_EQ(loaded.mesh.nodeCount(), 18u);
    const mesh::DataArray* velocity = loaded.mesh.pointData.find("velocity");
    ASSERT_NE(velocity, nullptr);
    for (std::size_t n = 0; n < loaded.mesh.nodeCount(); ++n) {
      const Vec3f p = loaded.mesh.points[n];
      const double scale = 1.0 + times[i];
      EXPECT_FLOAT_EQ(velocity->values[3 * n + 0], static_cast<float>(-scale * static_cast<double>(p.y())));
      EXPECT_FLOAT_EQ(velocity->values[3 * n + 1], static_cast<float>(scale * static_cast<double>(p.x())));
      EXPECT_FLOAT_EQ(velocity->values[3 * n + 2], static_cast<float>(scale * 0.25));
    }
  }
}

TEST(TimeSeries, ReadsFoamToVtkVtmSeries) {
  const std::vector<TimeSeriesEntry> entries = readTimeSeries(kData / "openfoam/vtk/cavity432.vtm.series");
  ASSERT_EQ(entries.size(), 3u);
  const double times[] = {0.0, 0.01, 0.02};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(entries[i].time, times[i]);
    EXPECT_EQ(entries[i].file.filename(), "cavity432_" + std::to_string(i) + ".vtm");
    EXPECT_EQ(entries[i].place, "files[" + std::to_string(i) + "]");
  }
}

TEST(TimeSeries, FoamToVtkLegacySeriesNamesAFileThatIsNotThere) {
  // foamToVTK v1912 -legacy writes the name "_0" for cavity432_0.vtk: the entry is reported.
  for (const char* folder : {"vtk-legacy-ascii", "vtk-legacy-binary"}) {
    const fs::path series = kData / "openfoam" / folder / "cavity432.vtk.series";
    EXPECT_EQ(errorOf([&] { readTimeSeries(series); }), series.string() + ": files[0]: file '_0': not found");
  }
}

TEST(TimeSeries, SortsByTimeAndTiesKeepFileOrder) {
  const fs::path pvd = "/collections/c.pvd";
  const std::vector<TimeSeriesEntry> entries = parseTimeSeries(R"(<VTKFile type="Collection"><Collection>
      <DataSet timestep="2" file="c.vtu"/>
      <DataSet timestep="-1e-3" file="a.vtu"/>
      <DataSet timestep=" 1 " file="b1.vtu"/>
      <DataSet timestep="1" file="sub/../b2.vtu"/>
    </Collection></VTKFile>)", pvd);
  ASSERT_EQ(entries.size(), 4u);
  EXPECT_EQ(entries[0].file, "/collections/a.vtu");
  EXPECT_EQ(entries[0].time, -1e-3);
  EXPECT_EQ(entries[1].file, "/collections/b1.vtu");
  EXPECT_EQ(entries[2].file, "/collections/b2.vtu");
  EXPECT_EQ(entries[2].place, "DataSet 3 (line 5)");
  EXPECT_EQ(entries[3].file, "/collections/c.vtu");

  const std::vector<TimeSeriesEntry> json = parseTimeSeries(
      R"({"file-series-version": "1.0", "files": [{"name": "t2.vtu", "time": 2}, {"name": "t1.vtu", "time": 1.5},
          {"name": "t1b.vtu", "time": 1.5, "extra": true}]})",
      "/s/x.vtu.series");
  ASSERT_EQ(json.size(), 3u);
  EXPECT_EQ(json[0].file, "/s/t1.vtu");
  EXPECT_EQ(json[1].file, "/s/t1b.vtu");
  EXPECT_EQ(json[2].file, "/s/t2.vtu");
  EXPECT_EQ(json[2].place, "files[0]");
}

TEST(TimeSeries, NamesOutsideTheFolderFollowThePiecePolicy) {
  const std::string pvd = R"(<VTKFile type="Collection"><Collection><DataSet timestep="0" file="ok.vtu"/>
      <DataSet timestep="1" file="../up.vtu"/></Collection></VTKFile>)";
  EXPECT_EQ(errorOf([&] { parseTimeSeries(pvd, "/d/c.pvd", false); }),
            "/d/c.pvd: DataSet 1 (line 2): file '../up.vtu': leaves the folder of the collection; its files must lie "
            "in it or below it (--allow-outside-pieces follows such paths)");
  const std::vector<TimeSeriesEntry> allowed = parseTimeSeries(pvd, "/d/c.pvd", true);
  ASSERT_EQ(allowed.size(), 2u);
  EXPECT_EQ(allowed[1].file, "/up.vtu");
  const std::string absolute = R"({"files": [{"name": "/etc/passwd", "time": 0}]})";
  EXPECT_NE(errorOf([&] { parseTimeSeries(absolute, "/d/c.vtk.series", false); })
                .find("/d/c.vtk.series: files[0]: file '/etc/passwd': leaves the folder"),
            std::string::npos);
  EXPECT_EQ(parseTimeSeries(absolute, "/d/c.vtk.series", true)[0].file, "/etc/passwd");
}

TEST(TimeSeries, EntriesMustBeRegularFilesThatExist) {
  test::TemporaryDirectory dir("series-files");
  writeText(dir / "a.vtu", "not checked here");
  fs::create_directory(dir / "folder.vtu");
  ASSERT_EQ(::mkfifo((dir / "pipe.vtu").c_str(), 0600), 0);
  writeText(dir / "inner.pvd", "<VTKFile/>");
  const auto seriesNaming = [&](const std::string& name) {
    writeText(dir / "s.vtu.series", R"({"files": [{"name": "a.vtu", "time": 0}, {"name": ")" + name + R"(", "time": 1}]})");
    return dir / "s.vtu.series";
  };
  const std::string source = (dir / "s.vtu.series").string();
  EXPECT_EQ(errorOf([&] { readTimeSeries(seriesNaming("missing.vtu")); }), source + ": files[1]: file 'missing.vtu': not found");
  EXPECT_EQ(errorOf([&] { readTimeSeries(seriesNaming("pipe.vtu")); }),
            source + ": files[1]: file 'pipe.vtu': not a regular file; inputs must be regular files");
  EXPECT_EQ(errorOf([&] { readTimeSeries(seriesNaming("folder.vtu")); }),
            source + ": files[1]: file 'folder.vtu': not a regular file; inputs must be regular files");
  EXPECT_EQ(errorOf([&] { readTimeSeries(seriesNaming("inner.pvd")); }),
            source + ": files[1]: file 'inner.pvd': is itself a time series; a collection must name mesh files");
  EXPECT_EQ(readTimeSeries(seriesNaming("a.vtu")).size(), 2u);
  // The collection itself must be a regular file, too (a FIFO would block).
  ASSERT_EQ(::mkfifo((dir / "p.pvd").c_str(), 0600), 0);
  EXPECT_NE(errorOf([&] { readTimeSeries(dir / "p.pvd"); }).find("not a regular file"), std::string::npos);
}

TEST(TimeSeries, MalformedPvdIsOneLineNamingThePlace) {
  const fs::path pvd = "/d/c.pvd";
  const auto error = [&](const std::string& text) { return errorOf([&] { parseTimeSeries(text, pvd); }); };
  EXPECT_EQ(error("<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" file=\"a.vtu\"/>"),
            "/d/c.pvd: line 1: XML error: Start-end tags mismatch");
  EXPECT_EQ(error("<VTKFile type=\"UnstructuredGrid\"/>"), "/d/c.pvd: VTKFile (line 1): type 'UnstructuredGrid' is not Collection");
  EXPECT_EQ(error("<Other/>"), "/d/c.pvd: no <VTKFile> root element (not a VTK XML file)");
  EXPECT_EQ(error("<VTKFile type=\"Collection\"/>"), "/d/c.pvd: VTKFile: no <Collection> element");
  EXPECT_EQ(error("<VTKFile type=\"Collection\"><Collection/></VTKFile>"), "/d/c.pvd: Collection: lists no files");
  const auto dataSet = [&](const std::string& attributes) {
    return error("<VTKFile type=\"Collection\"><Collection><DataSet " + attributes + "/></Collection></VTKFile>");
  };
  EXPECT_EQ(dataSet("file=\"a.vtu\""), "/d/c.pvd: DataSet 0 (line 1): missing timestep");
  EXPECT_EQ(dataSet("timestep=\"0.5s\" file=\"a.vtu\""), "/d/c.pvd: DataSet 0 (line 1): timestep '0.5s' is not a number");
  EXPECT_EQ(dataSet("timestep=\"\" file=\"a.vtu\""), "/d/c.pvd: DataSet 0 (line 1): timestep '' is not a number");
  EXPECT_EQ(dataSet("timestep=\"nan\" file=\"a.vtu\""), "/d/c.pvd: DataSet 0 (line 1): the time is not a finite number");
  EXPECT_EQ(dataSet("timestep=\"1e999\" file=\"a.vtu\""), "/d/c.pvd: DataSet 0 (line 1): timestep '1e999' is not a number");
  EXPECT_EQ(dataSet("timestep=\"0\""), "/d/c.pvd: DataSet 0 (line 1): missing file name");
  // Parts of one timestep (ParaView shows them together) are refused, not rendered as frames.
  EXPECT_EQ(error("<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" part=\"0\" file=\"a.vtu\"/>\n"
                  "<DataSet timestep=\"0\" part=\"1\" file=\"b.vtu\"/></Collection></VTKFile>"),
            "/d/c.pvd: DataSet 1 (line 2): part '1' of the timestep of DataSet 0 (line 1) (part '0'): timesteps split "
            "into parts are not supported; merge the parts into one file (.pvtu or .vtm)");
}

TEST(TimeSeries, MalformedSeriesJsonIsOneLineNamingThePlace) {
  const fs::path series = "/d/c.vtu.series";
  const auto error = [&](const std::string& text) { return errorOf([&] { parseTimeSeries(text, series); }); };
  EXPECT_NE(error(R"({"files": [{"name": "a.vtu", "time": 0})").find("/d/c.vtu.series: "), std::string::npos);  // truncated
  EXPECT_EQ(error("[]"), "/d/c.vtu.series: a .series file must be a JSON object");
  EXPECT_EQ(error("{}"), "/d/c.vtu.series: files: missing");
  EXPECT_EQ(error(R"({"files": {}})"), "/d/c.vtu.series: files: must be an array of {\"name\", \"time\"} objects");
  EXPECT_EQ(error(R"({"files": []})"), "/d/c.vtu.series: files: lists no files");
  EXPECT_EQ(error(R"({"files": [3]})"), "/d/c.vtu.series: files[0]: must be an object {\"name\": ..., \"time\": ...}");
  EXPECT_EQ(error(R"({"files": [{"time": 0}]})"), "/d/c.vtu.series: files[0]: \"name\" must be a string");
  EXPECT_EQ(error(R"({"files": [{"name": "a.vtu", "time": "0"}]})"), "/d/c.vtu.series: files[0]: \"time\" must be a number");
  EXPECT_EQ(error(R"({"files": [{"name": "", "time": 0}]})"), "/d/c.vtu.series: files[0]: missing file name");
  EXPECT_EQ(error(R"({"file-series-version": "2.0", "files": []})"),
            "/d/c.vtu.series: file-series-version: must be \"1.0\" (the only version ParaView writes)");
  EXPECT_EQ(error(R"({"files": [{"name": "a\u0000b.vtu", "time": 0}]})"),
            "/d/c.vtu.series: files[0]: file 'a\\u0000b.vtu': the name holds a NUL character");
  // The strict parser's refusals: a key given twice.
  EXPECT_NE(error(R"({"files": [{"name": "a.vtu", "name": "b.vtu", "time": 0}]})").find("name"), std::string::npos);
}

TEST(TimeSeries, IsTimeSeriesPathGoesByTheLastExtension) {
  EXPECT_TRUE(isTimeSeriesPath("a.pvd"));
  EXPECT_TRUE(isTimeSeriesPath("dir/a.VTK.SERIES"));
  EXPECT_TRUE(isTimeSeriesPath("a.vtm.series"));
  EXPECT_FALSE(isTimeSeriesPath("a.vtu"));
  EXPECT_FALSE(isTimeSeriesPath("series"));
  EXPECT_NE(errorOf([] { readMesh(kData / "real/pvd/box_series.pvd"); }).find("a time series, not one mesh"),
            std::string::npos);
}

}  // namespace
}  // namespace vrf::io
