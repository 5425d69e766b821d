// libFuzzer target for the camera files of `vrf camera convert`: VisIt views (JSON, .session XML),
// ParaView cameras (JSON, .pvcc XML) and vrf scene cameras. The first byte picks the reader, the
// rest is the file. A camera that reads is converted to the other tools' forms and written out
// and read back, as the command does. Only vrf::InputError is an expected outcome: anything else
// escapes and crashes the fuzzer. Seed it with tests/data camera files and scenes/*.json.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vrf/core/error.h"
#include "vrf/interchange/camera_exchange.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  namespace ix = vrf::interchange;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    ix::CameraDesc desc;
    switch (data[0] % 3) {
      case 0: {
        const ix::VisItView3D view = ix::parseVisItView(text, "fuzz.session");
        desc = ix::toCameraDesc(view, "fuzz.session");
        (void)ix::parseVisItView(ix::visItViewJson(ix::toVisItView(desc, &view)), "round trip");
        break;
      }
      case 1:
        desc = ix::toCameraDesc(ix::parseParaViewCamera(text, "fuzz.pvcc"), "fuzz.pvcc");
        break;
      default:
        desc = ix::parseVrfCamera(text, "fuzz.json");
        break;
    }
    const ix::ParaViewCamera camera = ix::toParaViewCamera(desc);
    (void)ix::parseParaViewCamera(ix::paraViewCameraPvcc(camera), "round trip");
    (void)ix::parseParaViewCamera(ix::paraViewCameraJson(camera), "round trip");
    (void)ix::parseVrfCamera(ix::vrfCameraJson(desc), "round trip");
    (void)ix::visItViewPython(ix::toVisItView(desc));
  } catch (const vrf::InputError&) {
    // Rejected input: the expected outcome for most mutations.
  }
  return 0;
}
