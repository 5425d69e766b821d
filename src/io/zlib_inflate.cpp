#include "zlib_inflate.h"

#include <zlib.h>

#include <limits>
#include <string>

#include "base64.h"

namespace vrf::io::detail {

void inflateBlock(std::span<const std::uint8_t> compressed, std::span<std::uint8_t> out) {
  // Blocks are at most a few MiB in practice, but uLong may be 32 bits: refuse what it cannot hold.
  if (compressed.size() > std::numeric_limits<uLong>::max() || out.size() > std::numeric_limits<uLong>::max())
    throw DecodeError("zlib block too large");
  std::uint8_t probe = 0;
  // zlib rejects a null or empty output buffer even for an empty stream; give it one byte then.
  Bytef* destination = out.empty() ? &probe : out.data();
  uLongf destinationSize = out.empty() ? 1 : static_cast<uLongf>(out.size());
  uLong sourceSize = static_cast<uLong>(compressed.size());
  const int status = uncompress2(destination, &destinationSize, compressed.data(), &sourceSize);
  // uncompress2 reports Z_BUF_ERROR only when the output is full but the stream goes on.
  if (status == Z_BUF_ERROR || (out.empty() && status == Z_OK && destinationSize != 0))
    throw DecodeError("zlib block inflates to more than its declared " + std::to_string(out.size()) + " bytes");
  if (status != Z_OK) throw DecodeError(std::string("corrupt zlib block (") + zError(status) + ")");
  const std::size_t produced = out.empty() ? 0 : destinationSize;
  if (produced != out.size())
    throw DecodeError("zlib block inflates to " + std::to_string(produced) + " bytes, declared " +
                      std::to_string(out.size()));
}

}  // namespace vrf::io::detail
