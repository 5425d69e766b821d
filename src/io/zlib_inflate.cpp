#include "zlib_inflate.h"

#include <libdeflate.h>

#include <memory>
#include <new>
#include <string>

#include "base64.h"

namespace vrf::io::detail {
namespace {

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* decompressor) const { libdeflate_free_decompressor(decompressor); }
};

/// One decompressor per thread: blocks are inflated in parallel, and a decompressor holds state.
libdeflate_decompressor& threadDecompressor() {
  thread_local const std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> decompressor(
      libdeflate_alloc_decompressor());
  if (!decompressor) throw std::bad_alloc();
  return *decompressor;
}

}  // namespace

void inflateBlock(std::span<const std::uint8_t> compressed, std::span<std::uint8_t> out) {
  // libdeflate (as zlib's uncompress) stops at the end of the stream and checks its Adler-32.
  std::uint8_t probe = 0;
  void* destination = out.empty() ? &probe : out.data();
  std::size_t produced = 0;
  const libdeflate_result status = libdeflate_zlib_decompress(&threadDecompressor(), compressed.data(),
                                                              compressed.size(), destination, out.size(), &produced);
  if (status == LIBDEFLATE_INSUFFICIENT_SPACE)
    throw DecodeError("zlib block inflates to more than its declared " + std::to_string(out.size()) + " bytes");
  if (status != LIBDEFLATE_SUCCESS) throw DecodeError("corrupt zlib block (data error)");
  if (produced != out.size())
    throw DecodeError("zlib block inflates to " + std::to_string(produced) + " bytes, declared " +
                      std::to_string(out.size()));
}

}  // namespace vrf::io::detail
