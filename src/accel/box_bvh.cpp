#include "vrf/accel/box_bvh.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#define VRF_HAVE_MXCSR 1
#endif

#include "vrf/accel/hex_intersect.h"
#include "vrf/core/error.h"
#include "vrf/core/fork_join_ordering.h"
#include "vrf/core/parallel.h"

namespace vrf::accel {

ScopedFlushDenormals::ScopedFlushDenormals() {
#ifdef VRF_HAVE_MXCSR
  saved_ = _mm_getcsr();
  _mm_setcsr(saved_ | 0x8040u);  // FTZ (bit 15) | DAZ (bit 6)
#endif
}

ScopedFlushDenormals::~ScopedFlushDenormals() {
#ifdef VRF_HAVE_MXCSR
  _mm_setcsr(saved_);
#endif
}

struct BoxBvh::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Bounds3f bounds;
  Vec3d paddedLower, paddedUpper;
  float pad = 0.0f;           ///< Added to every box on each side (absolute).
  double padT = 0.0;          ///< The same in ray units (directions are unit).
  BoxBoundsFunction boundsFunction = nullptr;
  const void* boundsUser = nullptr;
  std::atomic<std::int64_t> bytes{0};
  double buildSeconds = 0.0;
  std::mutex errorMutex;
  std::string firstError;
  /// Embree calls boundsCallback on its own (uninstrumented) worker threads during the build.
  ForkJoinOrdering buildOrdering;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  /// Throws InternalError if Embree reported an error since the last check.
  void check(const char* what) {
    const RTCError code = device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN;
    std::lock_guard<std::mutex> lock(errorMutex);
    if (code == RTC_ERROR_NONE && firstError.empty()) return;
    std::string message = "embree: " + std::string(what) + ": ";
    message += firstError.empty() ? "error code " + std::to_string(static_cast<int>(code)) : firstError;
    firstError.clear();
    throw InternalError(message);
  }
};

namespace {

void onEmbreeError(void* user, RTCError code, const char* text) {
  auto* impl = static_cast<BoxBvh::Impl*>(user);
  std::lock_guard<std::mutex> lock(impl->errorMutex);
  if (impl->firstError.empty()) {
    impl->firstError = std::string(text ? text : "unknown") + " (code " +
                       std::to_string(static_cast<int>(code)) + ")";
  }
}

bool onEmbreeMemory(void* user, ssize_t bytes, bool /*post*/) {
  static_cast<BoxBvh::Impl*>(user)->bytes += static_cast<std::int64_t>(bytes);
  return true;
}

void boundsCallback(const RTCBoundsFunctionArguments* args) {
  auto* impl = static_cast<BoxBvh::Impl*>(args->geometryUserPtr);
  impl->buildOrdering.taskStarts();
  const Bounds3f box = impl->boundsFunction(impl->boundsUser, args->primID);
  RTCBounds* out = args->bounds_o;
  out->lower_x = box.lower.x() - impl->pad;
  out->lower_y = box.lower.y() - impl->pad;
  out->lower_z = box.lower.z() - impl->pad;
  out->upper_x = box.upper.x() + impl->pad;
  out->upper_y = box.upper.y() + impl->pad;
  out->upper_z = box.upper.z() + impl->pad;
  impl->buildOrdering.taskEnds();
}

/// The intersect context extended with the visitor; Embree guarantees this pointer reaches the
/// callback (the ray pointer is not guaranteed to be ours).
struct QueryContext {
  RTCIntersectContext base;
  BoxVisitFunction visit;
  void* user;
  double tBase;  ///< Ray parameter of the re-based Embree origin.
  double tFar;   ///< Current far end (absolute ray parameter).
  double padT;
};

void intersectCallback(const RTCIntersectFunctionNArguments* args) {
  auto* ctx = reinterpret_cast<QueryContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const double newFar = ctx->visit(ctx->user, args->primID, ctx->tFar);
    if (!(newFar < ctx->tFar)) continue;  // collecting: tfar is never shrunk
    ctx->tFar = newFar;
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    const float far = std::nextafter(static_cast<float>(newFar - ctx->tBase + ctx->padT),
                                     std::numeric_limits<float>::infinity());
    float& tfar = RTCRayN_tfar(ray, args->N, i);
    tfar = std::min(tfar, std::max(far, 0.0f));
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_primID(hit, args->N, i) = args->primID;
  }
}

void occludedCallback(const RTCOccludedFunctionNArguments* /*args*/) {}

RTCBuildQuality embreeQuality(BvhQuality quality) {
  switch (quality) {
    case BvhQuality::Low: return RTC_BUILD_QUALITY_LOW;
    case BvhQuality::High: return RTC_BUILD_QUALITY_HIGH;
    case BvhQuality::Medium: break;
  }
  return RTC_BUILD_QUALITY_MEDIUM;
}

}  // namespace

BoxBvh::BoxBvh(std::uint32_t count, BoxBoundsFunction boxBounds, const void* user,
               BvhQuality quality)
    : impl_(std::make_unique<Impl>()) {
  if (count == 0) throw InternalError("BoxBvh: no primitives");
  const ScopedFlushDenormals flush;
  Impl& impl = *impl_;
  impl.boundsFunction = boxBounds;
  impl.boundsUser = user;

  // Scene bounds first: the pad is relative to the scene, since Embree's float traversal errs
  // by about 1e-7 of the coordinates near the re-based origin.
  constexpr std::size_t kGrain = 1u << 14;
  std::vector<Bounds3f> chunkBounds((count + kGrain - 1) / kGrain);
  parallelForChunks(count, kGrain, [&](std::size_t begin, std::size_t end) {
    Bounds3f b;
    for (std::size_t i = begin; i < end; ++i) b.extend(boxBounds(user, static_cast<std::uint32_t>(i)));
    chunkBounds[begin / kGrain] = b;
  });
  for (const Bounds3f& b : chunkBounds) impl.bounds.extend(b);
  const Vec3f size = impl.bounds.upper - impl.bounds.lower;
  const float scale = std::max({size.maxCoeff(), impl.bounds.lower.cwiseAbs().maxCoeff(),
                                impl.bounds.upper.cwiseAbs().maxCoeff()});
  if (!std::isfinite(scale)) throw InternalError("BoxBvh: non-finite box bounds");
  impl.pad = 1e-5f * std::max(scale, std::numeric_limits<float>::min());
  impl.padT = 2.0 * static_cast<double>(impl.pad);
  impl.paddedLower = impl.bounds.lower.cast<double>().array() - 2.0 * static_cast<double>(impl.pad);
  impl.paddedUpper = impl.bounds.upper.cast<double>().array() + 2.0 * static_cast<double>(impl.pad);

  impl.device = rtcNewDevice("verbose=0");
  if (!impl.device) {
    throw InternalError("embree: rtcNewDevice failed (error " +
                        std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  }
  rtcSetDeviceErrorFunction(impl.device, onEmbreeError, &impl);
  rtcSetDeviceMemoryMonitorFunction(impl.device, onEmbreeMemory, &impl);

  impl.scene = rtcNewScene(impl.device);
  rtcSetSceneFlags(impl.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl.scene, embreeQuality(quality));
  RTCGeometry geometry = rtcNewGeometry(impl.device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geometry, count);
  rtcSetGeometryUserData(geometry, &impl);
  rtcSetGeometryBoundsFunction(geometry, boundsCallback, nullptr);
  rtcSetGeometryIntersectFunction(geometry, intersectCallback);
  rtcSetGeometryOccludedFunction(geometry, occludedCallback);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl.scene, geometry);
  rtcReleaseGeometry(geometry);
  impl.check("creating the scene");

  const auto start = std::chrono::steady_clock::now();
  impl.buildOrdering.fork();
  rtcCommitScene(impl.scene);
  impl.buildOrdering.join();
  impl.buildSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  impl.check("building the BVH");
  impl.boundsFunction = nullptr;  // `user` is only valid during the build
  impl.boundsUser = nullptr;
}

BoxBvh::~BoxBvh() = default;

void BoxBvh::traverse(const Ray& ray, double tNear, double tFar, BoxVisitFunction visit,
                      void* user) const {
  const Impl& impl = *impl_;
  double t0 = tNear;
  double t1 = tFar;
  if (!clipToBounds(ray, impl.paddedLower, impl.paddedUpper, t0, t1)) return;
  const ScopedFlushDenormals flush;
  QueryContext ctx{};
  rtcInitIntersectContext(&ctx.base);
  ctx.visit = visit;
  ctx.user = user;
  ctx.tBase = t0 - impl.padT;
  ctx.tFar = tFar;
  ctx.padT = impl.padT;

  // Re-base the origin next to the boxes so that its float rounding is relative to the scene.
  const Vec3d origin = ray.at(ctx.tBase);
  RTCRayHit rayHit{};
  rayHit.ray.org_x = static_cast<float>(origin.x());
  rayHit.ray.org_y = static_cast<float>(origin.y());
  rayHit.ray.org_z = static_cast<float>(origin.z());
  rayHit.ray.dir_x = static_cast<float>(ray.direction.x());
  rayHit.ray.dir_y = static_cast<float>(ray.direction.y());
  rayHit.ray.dir_z = static_cast<float>(ray.direction.z());
  rayHit.ray.tnear = 0.0f;
  rayHit.ray.tfar = std::nextafter(static_cast<float>(t1 - ctx.tBase + impl.padT),
                                   std::numeric_limits<float>::infinity());
  rayHit.ray.mask = 0xFFFFFFFFu;
  rayHit.ray.time = 0.0f;
  rayHit.ray.flags = 0;
  rayHit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayHit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl.scene, &ctx.base, &rayHit);
}

const Bounds3f& BoxBvh::bounds() const { return impl_->bounds; }

std::size_t BoxBvh::memoryBytes() const {
  return static_cast<std::size_t>(std::max<std::int64_t>(impl_->bytes.load(), 0));
}

double BoxBvh::buildSeconds() const { return impl_->buildSeconds; }

}  // namespace vrf::accel
