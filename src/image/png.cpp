#include "vrf/image/png.h"

#include <png.h>

#include <cstdio>
#include <cstring>
#include <new>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"

// libpng reports errors by longjmp out of its error callback (throwing through C frames is not
// safe). So every call into libpng sits in a small function that sets the jump target and owns no
// object with a destructor; buffers live in the caller and the png structs in an RAII owner.

namespace vrf::image {
namespace {

constexpr std::size_t kMessageSize = 256;

// What the C callbacks share with us: plain data only.
struct PngContext {
  char message[kMessageSize] = "unknown libpng error";
  std::string* output = nullptr;  // write side
  std::string_view input;         // read side
  std::size_t position = 0;
};

PngContext& contextOf(png_const_structrp png, bool io) {
  return *static_cast<PngContext*>(io ? png_get_io_ptr(png) : png_get_error_ptr(png));
}

void onError(png_structp png, png_const_charp message) {
  std::snprintf(contextOf(png, false).message, kMessageSize, "%s", message);
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}  // e.g. a bad ancillary chunk: not a failure

void onWrite(png_structp png, png_bytep data, std::size_t size) {
  bool outOfMemory = false;
  try {
    contextOf(png, true).output->append(reinterpret_cast<const char*>(data), size);
  } catch (const std::bad_alloc&) {
    outOfMemory = true;  // leave the handler before jumping
  }
  if (outOfMemory) png_error(png, "out of memory");
}

void onFlush(png_structp) {}

void onRead(png_structp png, png_bytep data, std::size_t size) {
  PngContext& context = contextOf(png, true);
  if (size > context.input.size() - context.position) png_error(png, "unexpected end of file (truncated?)");
  std::memcpy(data, context.input.data() + context.position, size);
  context.position += size;
}

// Owns a libpng read or write struct and its info struct.
class PngHandle {
 public:
  PngHandle(PngContext& context, bool write) : write_(write) {
    png_ = write ? png_create_write_struct(PNG_LIBPNG_VER_STRING, &context, onError, onWarning)
                 : png_create_read_struct(PNG_LIBPNG_VER_STRING, &context, onError, onWarning);
    if (png_ != nullptr) info_ = png_create_info_struct(png_);
    if (info_ == nullptr) {
      release();
      throw InternalError("libpng: cannot create a png struct");
    }
  }
  ~PngHandle() { release(); }
  PngHandle(const PngHandle&) = delete;
  PngHandle& operator=(const PngHandle&) = delete;
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  void release() {
    if (write_) png_destroy_write_struct(&png_, &info_);
    else png_destroy_read_struct(&png_, &info_, nullptr);
  }
  bool write_;
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

bool writeAll(png_structp png, png_infop info, const EncodedPreview& preview, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_IHDR(png, info, static_cast<png_uint_32>(preview.width), static_cast<png_uint_32>(preview.height),
               preview.bitDepth, preview.channels == 4 ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

bool readHeader(png_structp png, png_infop info) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_user_limits(png, static_cast<png_uint_32>(kMaxImageDimension), static_cast<png_uint_32>(kMaxImageDimension));
  png_read_info(png, info);
  png_set_expand(png);       // palette -> RGB, gray < 8 bit -> 8 bit, tRNS -> alpha
  png_set_gray_to_rgb(png);  // the Image always has R, G, B
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  return true;
}

bool readRows(png_structp png, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, nullptr);  // a file cut before IEND is truncated too
  return true;
}

std::vector<png_bytep> rowPointers(std::vector<unsigned char>& bytes, std::size_t height, std::size_t rowBytes) {
  std::vector<png_bytep> rows(height);
  for (std::size_t y = 0; y < height; ++y) rows[y] = bytes.data() + y * rowBytes;
  return rows;
}

}  // namespace

std::string encodePng(const EncodedPreview& preview, std::string_view name) {
  if (preview.width < 1 || preview.height < 1 || (preview.channels != 3 && preview.channels != 4) ||
      (preview.bitDepth != 8 && preview.bitDepth != 16))
    throw InternalError(std::string(name) + ": cannot encode an empty or malformed preview as PNG");
  const std::size_t bytesPerSample = preview.bitDepth == 16 ? 2 : 1;
  std::vector<unsigned char> bytes(preview.codes.size() * bytesPerSample);
  for (std::size_t i = 0; i < preview.codes.size(); ++i) {
    if (bytesPerSample == 1) {
      bytes[i] = static_cast<unsigned char>(preview.codes[i]);
    } else {  // PNG stores 16-bit samples big-endian
      bytes[2 * i] = static_cast<unsigned char>(preview.codes[i] >> 8);
      bytes[2 * i + 1] = static_cast<unsigned char>(preview.codes[i] & 0xffu);
    }
  }
  const std::size_t rowBytes = static_cast<std::size_t>(preview.width) * static_cast<std::size_t>(preview.channels) * bytesPerSample;
  std::vector<png_bytep> rows = rowPointers(bytes, static_cast<std::size_t>(preview.height), rowBytes);

  std::string output;
  PngContext context;
  context.output = &output;
  PngHandle handle(context, true);
  png_set_write_fn(handle.png(), &context, onWrite, onFlush);
  if (!writeAll(handle.png(), handle.info(), preview, rows.data()))
    throwInputError(name, "", std::string("cannot encode PNG: ") + context.message);
  return output;
}

void writePngPreview(const Image& image, const std::filesystem::path& path, const PreviewOptions& options) {
  const std::string bytes = encodePng(encodePreview(image, options), path.string());
  AtomicOutputFile file(path);
  file.write(bytes);
  file.commit();
}

Image decodePng(std::string_view bytes, std::string_view source) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
    throwInputError(source, "", "not a PNG file (bad signature)");
  PngContext context;
  context.input = bytes;
  PngHandle handle(context, false);
  png_set_read_fn(handle.png(), &context, onRead);
  if (!readHeader(handle.png(), handle.info()))
    throwInputError(source, "header", std::string("cannot read PNG: ") + context.message);

  const std::int64_t width = png_get_image_width(handle.png(), handle.info());
  const std::int64_t height = png_get_image_height(handle.png(), handle.info());
  const int channels = png_get_channels(handle.png(), handle.info());
  const int bitDepth = png_get_bit_depth(handle.png(), handle.info());
  requireSaneImageSize(source, width, height, channels);
  const std::size_t bytesPerSample = bitDepth == 16 ? 2 : 1;
  const std::size_t rowBytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels) * bytesPerSample;
  if ((channels != 3 && channels != 4) || (bitDepth != 8 && bitDepth != 16) ||
      png_get_rowbytes(handle.png(), handle.info()) != rowBytes)
    throwInputError(source, "header", "unsupported PNG layout after expansion");

  std::vector<unsigned char> pixels(static_cast<std::size_t>(height) * rowBytes);
  std::vector<png_bytep> rows = rowPointers(pixels, static_cast<std::size_t>(height), rowBytes);
  if (!readRows(handle.png(), rows.data()))
    throwInputError(source, "pixels", std::string("cannot read PNG: ") + context.message);

  std::vector<std::string> names{"R", "G", "B"};
  if (channels == 4) names.emplace_back("A");
  Image image(static_cast<int>(width), static_cast<int>(height), names);
  const float maxCode = bitDepth == 16 ? 65535.0f : 255.0f;
  for (std::size_t p = 0; p < image.pixelCount(); ++p) {
    for (int c = 0; c < channels; ++c) {
      const unsigned char* sample = pixels.data() + (p * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)) * bytesPerSample;
      const unsigned code = bytesPerSample == 1 ? sample[0] : (unsigned{sample[0]} << 8) | sample[1];
      image.plane(c)[p] = static_cast<float>(code) / maxCode;
    }
  }
  return image;
}

Image readPng(const std::filesystem::path& path) { return decodePng(readWholeFile(path), path.string()); }

}  // namespace vrf::image
