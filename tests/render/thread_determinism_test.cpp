// The image is the same bits for any thread count (volume_renderer.h): checked in explicit
// arenas of 1, 3, 4 and 8 threads, with proof that the work really spread over several threads
// (the ids of the threads that finished tiles, seen through the progress callback).
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <numbers>
#include <set>
#include <thread>

#include "support/explicit_arena.h"
#include "vrf/accel/cell_traversal.h"
#include "vrf/gen/generator.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {
namespace {

struct ArenaRender {
  image::Image image;
  std::size_t threadsSeen = 0;  ///< Distinct threads that finished at least one tile.
};

class ThreadDeterminism : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    gen::GenerateOptions g;
    g.flow = "abc";
    g.resolution = std::array<int, 3>{10, 10, 10};
    g.jitter = 0.1;
    mesh_ = new mesh::HexMesh(gen::generateMesh(g));
    // The 2π box scaled to [-1, 1]^3 so the camera below frames it.
    for (Vec3f& p : mesh_->points) p = (p / float(std::numbers::pi)) - Vec3f::Ones();
  }
  static void TearDownTestSuite() {
    delete mesh_;
    mesh_ = nullptr;
  }

  static ArenaRender renderIn(int threads, const char* model) {
    SceneDesc scene = parseScene(std::string(R"({"input": "unused.vtu", "model": ")") + model + "\"}", "test");
    scene.optics.sigma0 = 4.0;
    const auto traversal = accel::makeCellTraversal(*mesh_);
    const PreparedField field = prepareField(*mesh_, scene, "test");
    RenderParameters p = resolveParameters(scene, field);
    p.step = 0.02;
    const VolumeRenderer renderer(field, *traversal, p);
    CameraDesc d;
    d.position = {0.3, -4.0, 0.6};
    d.viewAngle = 35.0;
    std::mutex mutex;
    std::condition_variable anotherThread;
    std::set<std::thread::id> ids;
    ArenaRender result;
    test::runInArena(threads, [&] {
      FrameStats stats;
      // 96 x 80 px = 30 tiles: enough work for every thread of the arena to take some.
      result.image = renderer.render(Camera(d, 96, 80), stats, [&](double) {
        std::unique_lock lock(mutex);
        const bool first = ids.insert(std::this_thread::get_id()).second;
        if (first) anotherThread.notify_all();
        // The first thread to finish a tile waits (up to 10 s) until a second thread has finished
        // one, so that even on a loaded machine the arena's other threads take tiles (a fixed
        // pause once lost that race under load); the pixels do not depend on who renders them.
        if (first && ids.size() == 1 && threads > 1)
          anotherThread.wait_for(lock, std::chrono::seconds(10), [&] { return ids.size() > 1; });
      });
    });
    result.threadsSeen = ids.size();
    return result;
  }

  static mesh::HexMesh* mesh_;
};

mesh::HexMesh* ThreadDeterminism::mesh_ = nullptr;

TEST_F(ThreadDeterminism, ImagesAreBitwiseEqualInArenasOf1_3_4And8Threads) {
  for (const char* model : {"eigen", "tensor"}) {
    SCOPED_TRACE(model);
    const ArenaRender one = renderIn(1, model);
    EXPECT_EQ(one.threadsSeen, 1u);
    for (const int threads : {3, 4, 8}) {
      const ArenaRender many = renderIn(threads, model);
      EXPECT_TRUE(image::identical(one.image, many.image))
          << threads << " threads: " << image::firstDifference(one.image, many.image);
      EXPECT_LE(many.threadsSeen, static_cast<std::size_t>(threads));
      // The arena really ran the tiles on several threads (else the comparison proves nothing).
      if (threads == 4) {
        EXPECT_GT(many.threadsSeen, 1u);
      }
    }
  }
}

}  // namespace
}  // namespace vrf::render
