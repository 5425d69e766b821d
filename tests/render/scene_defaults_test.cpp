// The scene defaults live in one place (the SceneDesc member initialisers, tabulated by
// sceneKeys()); these tests hold docs/scene.md, the parser and the renderer's own parameter
// defaults to that table.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "vrf/core/error.h"
#include "vrf/render/scene.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {
namespace {

struct Row {
  std::string key, defaultText, meaning;
};

/// The rows of the first markdown table whose header is "| key | default | meaning |".
std::vector<Row> docsTable(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<Row> rows;
  std::string line;
  bool inTable = false;
  while (std::getline(in, line)) {
    if (line == "| key | default | meaning |") {
      inTable = true;
      continue;
    }
    if (!inTable) continue;
    if (line.rfind("|---", 0) == 0) continue;
    if (line.empty() || line[0] != '|') break;
    std::vector<std::string> cells;
    std::size_t start = 1;
    for (std::size_t bar = line.find(" |", start); bar != std::string::npos; bar = line.find(" |", start)) {
      cells.push_back(line.substr(start, bar - start));
      start = bar + 2;
    }
    for (std::string& c : cells) c.erase(0, c.find_first_not_of(' '));
    EXPECT_EQ(cells.size(), 3u) << line;
    if (cells.size() == 3) {
      std::string key = cells[0];
      if (key.size() >= 2 && key.front() == '`' && key.back() == '`') key = key.substr(1, key.size() - 2);
      rows.push_back({key, cells[1], cells[2]});
    }
  }
  return rows;
}

TEST(SceneDefaults, DocsTableIsTheDefaultsTable) {
  const std::vector<Row> docs = docsTable(std::string(VRF_TEST_SOURCE_DIR) + "/../docs/scene.md");
  const std::vector<SceneKey>& keys = sceneKeys();
  ASSERT_EQ(docs.size(), keys.size()) << "docs/scene.md's table should be:\n" << sceneKeysMarkdown();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(docs[i].key, keys[i].key) << "row " << i;
    EXPECT_EQ(docs[i].defaultText, keys[i].defaultText) << keys[i].key;
    EXPECT_EQ(docs[i].meaning, keys[i].meaning) << keys[i].key;
  }
}

TEST(SceneDefaults, TableShowsTheValuesTheParserApplies) {
  // Expected texts from the schema as published before the table existed (docs/scene.md).
  const auto text = [](const std::string& key) {
    for (const SceneKey& k : sceneKeys())
      if (k.key == key) return k.defaultText;
    return std::string("(missing)");
  };
  EXPECT_EQ(text("sampling.early_termination"), "0.995");
  EXPECT_EQ(text("optics.albedo"), "`[0.9, 0.92, 0.95]`");
  EXPECT_EQ(text("optics.ambient"), "0.1");
  EXPECT_EQ(text("optics.diffuse"), "0.6");
  EXPECT_EQ(text("optics.specular"), "0.3");
  EXPECT_EQ(text("optics.shininess"), "20");
  EXPECT_EQ(text("optics.epsilon_u"), "1e-8");
  EXPECT_EQ(text("camera.view_up"), "`[0, 0, 1]`");
  EXPECT_EQ(text("model"), "`\"tensor\"`");
  EXPECT_EQ(text("sampling.traversal"), "`\"walk\"`");
  EXPECT_EQ(text("output"), "`\"out/render.exr\"`");
  EXPECT_EQ(text("image.width"), "512");
  // Issue 14's first-picture defaults.
  EXPECT_EQ(text("image.exposure"), "auto");
  EXPECT_EQ(text("light.type"), "`\"directional\"`");
  EXPECT_EQ(text("light.direction"), "`[0, -0.5, 0.866025]`");
}

TEST(SceneDefaults, TheDefaultExtinctionIsOpticalDepthTenAcrossTheThinnestExtent) {
  // The channel395 box, 4 x 2 x 2: sigma0 = 10 / 2; an explicit sigma0 is kept.
  SceneDesc scene;
  PreparedField field;
  field.bounds.extend(Vec3f(0, 0, 0));
  field.bounds.extend(Vec3f(4, 2, 2));
  EXPECT_DOUBLE_EQ(resolveParameters(scene, field).sigma0, 5.0);
  scene.optics.sigma0 = 40.0;
  EXPECT_DOUBLE_EQ(resolveParameters(scene, field).sigma0, 40.0);
}

TEST(SceneDefaults, AnExplicitExposureIsKeptEvenAtZero) {
  EXPECT_EQ(parseScene(R"({"input": "m.vtu", "image": {"exposure": 0}})", "s.json").image.exposure, 0.0);
  EXPECT_EQ(parseScene(R"({"input": "m.vtu"})", "s.json", {"image.exposure=-1.5"}).image.exposure, -1.5);
  EXPECT_THROW(parseScene(R"({"input": "m.vtu"})", "s.json", {"image.exposure=31"}), InputError);
}

TEST(SceneDefaults, EveryTabulatedKeyIsOneTheParserReads) {
  // A key the parser does not know is refused as "unknown key"; any other error (here: null is
  // not a valid value) means the parser read it.
  for (const SceneKey& k : sceneKeys()) {
    if (k.key == "input") continue;
    std::vector<std::string> overrides;
    overrides.reserve(2);
    overrides.emplace_back("input.file=m.vtu");
    overrides.push_back(k.key);
    overrides.back() += "=null";
    try {
      parseScene(R"({"input": "m.vtu"})", "s.json", overrides);
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
    }
  }
}

TEST(SceneDefaults, ResolvedRendererParametersCarryTheSceneDefaults) {
  // RenderParameters has no defaults of its own: every value comes from the scene through
  // resolveParameters, so a default scene must resolve to the scene's defaults.
  const SceneDesc scene;
  const PreparedField field;
  const RenderParameters p = resolveParameters(scene, field);
  EXPECT_EQ(p.earlyTermination, scene.sampling.earlyTermination);
  EXPECT_EQ(p.albedo, Vec3d(scene.optics.albedo[0], scene.optics.albedo[1], scene.optics.albedo[2]));
  EXPECT_EQ(p.ambient, scene.optics.ambient);
  EXPECT_EQ(p.diffuse, scene.optics.diffuse);
  EXPECT_EQ(p.specular, scene.optics.specular);
  EXPECT_EQ(p.lobe.p, scene.optics.shininess);
  EXPECT_EQ(p.lightIntensity, scene.light.intensity);
  EXPECT_EQ(p.lightDirection, scene.light.direction);
  EXPECT_EQ(p.depthThreshold, scene.image.depthThreshold);
  EXPECT_EQ(p.background, Vec3d(scene.optics.background[0], scene.optics.background[1], scene.optics.background[2]));
}

}  // namespace
}  // namespace vrf::render
