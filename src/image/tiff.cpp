#include "vrf/image/tiff.h"

#include <tiffio.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/image/preview.h"

// libtiff reports errors through a handler and an error return (no longjmp), so its calls can
// sit in ordinary C++ code. Files are read from and written to memory through TIFFClientOpenExt,
// with a per-handle error handler that keeps the first message for the InputError.

namespace vrf::image {
namespace {

constexpr std::size_t kMessageSize = 256;
/// The largest single allocation libtiff may make for an untrusted file (strip buffers, tags).
constexpr tmsize_t kMaxTiffAllocation = tmsize_t{1} << 30;

/// What the C callbacks share with us: a read-only input, or a growing output buffer.
struct TiffStream {
  char message[kMessageSize] = "";
  std::string_view input;         // read side
  std::string* output = nullptr;  // write side
  std::uint64_t position = 0;

  std::uint64_t size() const { return output != nullptr ? output->size() : input.size(); }
  const char* data() const { return output != nullptr ? output->data() : input.data(); }
};

TiffStream& streamOf(thandle_t handle) { return *static_cast<TiffStream*>(handle); }

int onError(TIFF*, void* user, const char* module, const char* format, va_list arguments) {
  auto& stream = *static_cast<TiffStream*>(user);
  if (stream.message[0] == '\0') {  // keep the first message: later ones are consequences
    char text[kMessageSize];
    std::vsnprintf(text, kMessageSize, format, arguments);
    if (module != nullptr && module[0] != '\0')
      std::snprintf(stream.message, kMessageSize, "%.80s: %.160s", module, text);
    else
      std::snprintf(stream.message, kMessageSize, "%s", text);
  }
  return 1;  // handled: libtiff must not also print to stderr
}

int onWarning(TIFF*, void*, const char*, const char*, va_list) { return 1; }  // unknown tags etc.

tmsize_t onRead(thandle_t handle, void* data, tmsize_t size) {
  TiffStream& s = streamOf(handle);
  if (size <= 0 || s.position >= s.size()) return 0;
  const std::uint64_t count = std::min<std::uint64_t>(static_cast<std::uint64_t>(size), s.size() - s.position);
  std::memcpy(data, s.data() + s.position, count);
  s.position += count;
  return static_cast<tmsize_t>(count);
}

tmsize_t onWrite(thandle_t handle, void* data, tmsize_t size) {
  TiffStream& s = streamOf(handle);
  if (s.output == nullptr || size < 0) return -1;
  const auto count = static_cast<std::uint64_t>(size);
  try {
    if (s.position + count > s.output->size()) s.output->resize(s.position + count);
  } catch (const std::bad_alloc&) {
    return -1;
  }
  std::memcpy(s.output->data() + s.position, data, count);
  s.position += count;
  return size;
}

toff_t onSeek(thandle_t handle, toff_t offset, int whence) {
  TiffStream& s = streamOf(handle);
  std::uint64_t base = 0;
  if (whence == SEEK_CUR) base = s.position;
  else if (whence == SEEK_END) base = s.size();
  if (offset > std::numeric_limits<std::uint64_t>::max() - base) return static_cast<toff_t>(-1);
  s.position = base + offset;
  return s.position;
}

int onClose(thandle_t) { return 0; }
toff_t onSize(thandle_t handle) { return streamOf(handle).size(); }
int onMap(thandle_t, void**, toff_t*) { return 0; }  // no mapping: reads go through onRead
void onUnmap(thandle_t, void*, toff_t) {}

/// Owns an open TIFF handle on a TiffStream.
class TiffHandle {
 public:
  TiffHandle(TiffStream& stream, std::string_view name, const char* mode) {
    TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
    if (options == nullptr) throw InternalError("libtiff: cannot allocate open options");
    TIFFOpenOptionsSetMaxSingleMemAlloc(options, kMaxTiffAllocation);
    TIFFOpenOptionsSetErrorHandlerExtR(options, onError, &stream);
    TIFFOpenOptionsSetWarningHandlerExtR(options, onWarning, &stream);
    const std::string file(name);
    tiff_ = TIFFClientOpenExt(file.c_str(), mode, &stream, onRead, onWrite, onSeek, onClose, onSize, onMap,
                              onUnmap, options);
    TIFFOpenOptionsFree(options);
  }
  ~TiffHandle() { close(); }
  TiffHandle(const TiffHandle&) = delete;
  TiffHandle& operator=(const TiffHandle&) = delete;

  TIFF* get() const { return tiff_; }
  /// Closes the handle (a writer flushes its directory here).
  void close() {
    if (tiff_ != nullptr) TIFFClose(tiff_);
    tiff_ = nullptr;
  }

 private:
  TIFF* tiff_ = nullptr;
};

std::string libraryMessage(const TiffStream& stream) {
  return stream.message[0] != '\0' ? std::string(stream.message) : std::string("malformed file");
}

std::string photometricName(std::uint16_t photometric) {
  switch (photometric) {
    case PHOTOMETRIC_MINISWHITE: return "MinIsWhite greyscale";
    case PHOTOMETRIC_PALETTE: return "palette colour";
    case PHOTOMETRIC_MASK: return "transparency mask";
    case PHOTOMETRIC_SEPARATED: return "separated (CMYK) colour";
    case PHOTOMETRIC_YCBCR: return "YCbCr colour";
    case PHOTOMETRIC_CIELAB: return "CIE L*a*b* colour";
    default: return "photometric interpretation " + std::to_string(photometric);
  }
}

std::string sampleFormatName(std::uint16_t format) {
  switch (format) {
    case SAMPLEFORMAT_UINT: return "unsigned";
    case SAMPLEFORMAT_INT: return "signed integer";
    case SAMPLEFORMAT_IEEEFP: return "float";
    default: return "sample format " + std::to_string(format);
  }
}

/// The layout of the open file's current directory; InputError for what readTiff does not support.
TiffLayout readLayout(TIFF* tiff, std::string_view source) {
  const auto unsupported = [&](const std::string& what) {
    throwInputError(source, "header", "unsupported TIFF: " + what);
  };
  std::uint32_t width = 0, height = 0;
  std::uint16_t samples = 1, bits = 1, format = SAMPLEFORMAT_UINT, photometric = 0;
  std::uint16_t planar = PLANARCONFIG_CONTIG, orientation = ORIENTATION_TOPLEFT;
  if (TIFFGetField(tiff, TIFFTAG_IMAGEWIDTH, &width) != 1 || TIFFGetField(tiff, TIFFTAG_IMAGELENGTH, &height) != 1)
    throwInputError(source, "header", "TIFF has no image width or length");
  if (TIFFGetField(tiff, TIFFTAG_PHOTOMETRIC, &photometric) != 1)
    throwInputError(source, "header", "TIFF has no photometric interpretation");
  TIFFGetFieldDefaulted(tiff, TIFFTAG_SAMPLESPERPIXEL, &samples);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetFieldDefaulted(tiff, TIFFTAG_ORIENTATION, &orientation);
  std::uint16_t extraCount = 0;
  std::uint16_t* extraTypes = nullptr;
  TIFFGetFieldDefaulted(tiff, TIFFTAG_EXTRASAMPLES, &extraCount, &extraTypes);

  TiffLayout layout;
  layout.width = static_cast<int>(std::min<std::uint32_t>(width, std::numeric_limits<int>::max()));
  layout.height = static_cast<int>(std::min<std::uint32_t>(height, std::numeric_limits<int>::max()));
  layout.samplesPerPixel = samples;
  layout.bitsPerSample = bits;
  if (photometric == PHOTOMETRIC_MINISBLACK) layout.greyscale = true;
  else if (photometric != PHOTOMETRIC_RGB) unsupported(photometricName(photometric) + " (expected RGB or MinIsBlack greyscale)");
  const int colourSamples = layout.greyscale ? 1 : 3;
  if (samples < colourSamples || samples > colourSamples + 1)
    unsupported(std::to_string(samples) + " samples per pixel for " + (layout.greyscale ? "greyscale" : "RGB") +
                " (expected " + std::to_string(colourSamples) + " or " + std::to_string(colourSamples + 1) + ")");
  layout.alpha = samples == colourSamples + 1;
  layout.associatedAlpha = layout.alpha && extraCount >= 1 && extraTypes != nullptr && extraTypes[0] == EXTRASAMPLE_ASSOCALPHA;
  const bool integerCodes = format == SAMPLEFORMAT_UINT && (bits == 8 || bits == 16);
  layout.floatSamples = format == SAMPLEFORMAT_IEEEFP && bits == 32;
  if (!integerCodes && !layout.floatSamples)
    unsupported(std::to_string(bits) + "-bit " + sampleFormatName(format) +
                " samples (expected 8- or 16-bit unsigned or 32-bit float)");
  if (planar != PLANARCONFIG_CONTIG && samples > 1) unsupported("separate planar configuration (expected contiguous)");
  if (orientation != ORIENTATION_TOPLEFT) unsupported("orientation " + std::to_string(orientation) + " (expected 1, top-left)");
  if (TIFFIsTiled(tiff) != 0) unsupported("tiled layout (expected strips)");
  requireSaneImageSize(source, width, height, samples);
  return layout;
}

void requireTiffSignature(std::string_view bytes, std::string_view source) {
  if (!hasTiffSignature(bytes)) throwInputError(source, "", "not a TIFF file (bad signature)");
}

template <typename Sample>
Sample loadSample(const unsigned char* bytes) {
  Sample value;
  std::memcpy(&value, bytes, sizeof value);
  return value;
}

}  // namespace

bool hasTiffSignature(std::string_view bytes) {
  return bytes.starts_with(std::string_view("II*\0", 4)) || bytes.starts_with(std::string_view("MM\0*", 4));
}

TiffLayout decodeTiffLayout(std::string_view bytes, std::string_view source) {
  requireTiffSignature(bytes, source);
  TiffStream stream;
  stream.input = bytes;
  TiffHandle handle(stream, source, "rm");
  if (handle.get() == nullptr) throwInputError(source, "header", "cannot read TIFF: " + libraryMessage(stream));
  return readLayout(handle.get(), source);
}

Image decodeTiff(std::string_view bytes, std::string_view source) {
  requireTiffSignature(bytes, source);
  TiffStream stream;
  stream.input = bytes;
  TiffHandle handle(stream, source, "rm");
  if (handle.get() == nullptr) throwInputError(source, "header", "cannot read TIFF: " + libraryMessage(stream));
  TIFF* tiff = handle.get();
  const TiffLayout layout = readLayout(tiff, source);

  const auto width = static_cast<std::size_t>(layout.width);
  const auto samples = static_cast<std::size_t>(layout.samplesPerPixel);
  const std::size_t bytesPerSample = static_cast<std::size_t>(layout.bitsPerSample) / 8;
  const std::size_t rowBytes = width * samples * bytesPerSample;
  if (TIFFScanlineSize64(tiff) != rowBytes) throwInputError(source, "header", "TIFF scanline size does not match its layout");

  std::vector<std::string> names{"R", "G", "B"};
  if (layout.alpha) names.emplace_back("A");
  Image image(layout.width, layout.height, names);
  const float maxCode = layout.bitsPerSample == 16 ? 65535.0f : 255.0f;
  const std::size_t colourSamples = layout.greyscale ? 1 : 3;
  std::vector<unsigned char> row(rowBytes);
  std::vector<float> pixel(samples);
  for (int y = 0; y < layout.height; ++y) {
    if (TIFFReadScanline(tiff, row.data(), static_cast<std::uint32_t>(y), 0) < 0)
      throwInputError(source, "row " + std::to_string(y), "cannot read TIFF: " + libraryMessage(stream));
    for (std::size_t x = 0; x < width; ++x) {
      for (std::size_t s = 0; s < samples; ++s) {
        const unsigned char* at = row.data() + (x * samples + s) * bytesPerSample;
        if (layout.floatSamples) pixel[s] = loadSample<float>(at);
        else if (bytesPerSample == 2) pixel[s] = static_cast<float>(loadSample<std::uint16_t>(at)) / maxCode;
        else pixel[s] = static_cast<float>(at[0]) / maxCode;
      }
      const float alpha = layout.alpha ? pixel[colourSamples] : 1.0f;
      for (int c = 0; c < 3; ++c) {
        float v = pixel[layout.greyscale ? 0 : static_cast<std::size_t>(c)];
        // Bring alpha to the Image convention of the encoding: straight codes, premultiplied floats.
        if (layout.alpha && !layout.floatSamples && layout.associatedAlpha) v = alpha > 0.0f ? std::min(v / alpha, 1.0f) : 0.0f;
        if (layout.alpha && layout.floatSamples && !layout.associatedAlpha) v *= alpha;
        image.at(static_cast<int>(x), y, c) = v;
      }
      if (layout.alpha) image.at(static_cast<int>(x), y, 3) = alpha;
    }
  }
  return image;
}

Image readTiff(const std::filesystem::path& path) { return decodeTiff(readWholeFile(path), path.string()); }

std::string encodeTiff(const Image& image, std::string_view name, const TiffWriteOptions& options) {
  const int bits = options.bitsPerSample;
  if (bits != 8 && bits != 16 && bits != 32)
    throw InternalError(std::string(name) + ": TIFF samples must be 8, 16 or 32 bits, not " + std::to_string(bits));
  if (image.width() < 1 || image.height() < 1) throw InternalError(std::string(name) + ": cannot encode an empty image as TIFF");
  std::vector<int> channels{image.channel("R")};
  if (!options.greyscale) {
    channels.push_back(image.channel("G"));
    channels.push_back(image.channel("B"));
  }
  const int alphaChannel = image.findChannel("A");
  const auto samples = static_cast<std::uint16_t>(channels.size() + (options.writeAlpha ? 1 : 0));
  const std::size_t bytesPerSample = static_cast<std::size_t>(bits) / 8;

  std::string output;
  TiffStream stream;
  stream.output = &output;
  TiffHandle handle(stream, name, options.bigEndian ? "wb" : "wl");
  TIFF* tiff = handle.get();
  const auto fail = [&](const char* what) {
    throwInputError(name, what, "cannot write TIFF: " + libraryMessage(stream));
  };
  if (tiff == nullptr) fail("open");
  const auto width = static_cast<std::uint32_t>(image.width());
  bool ok = TIFFSetField(tiff, TIFFTAG_IMAGEWIDTH, width) == 1 &&
            TIFFSetField(tiff, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(image.height())) == 1 &&
            TIFFSetField(tiff, TIFFTAG_SAMPLESPERPIXEL, samples) == 1 &&
            TIFFSetField(tiff, TIFFTAG_BITSPERSAMPLE, static_cast<std::uint16_t>(bits)) == 1 &&
            TIFFSetField(tiff, TIFFTAG_SAMPLEFORMAT,
                         static_cast<std::uint16_t>(bits == 32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT)) == 1 &&
            TIFFSetField(tiff, TIFFTAG_PHOTOMETRIC,
                         static_cast<std::uint16_t>(options.greyscale ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB)) == 1 &&
            TIFFSetField(tiff, TIFFTAG_PLANARCONFIG, static_cast<std::uint16_t>(PLANARCONFIG_CONTIG)) == 1 &&
            TIFFSetField(tiff, TIFFTAG_ORIENTATION, static_cast<std::uint16_t>(ORIENTATION_TOPLEFT)) == 1 &&
            TIFFSetField(tiff, TIFFTAG_COMPRESSION,
                         static_cast<std::uint16_t>(options.compress ? COMPRESSION_ADOBE_DEFLATE : COMPRESSION_NONE)) == 1 &&
            TIFFSetField(tiff, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(tiff, 0)) == 1;
  if (ok && options.writeAlpha) {
    std::uint16_t extra = bits == 32 ? EXTRASAMPLE_ASSOCALPHA : EXTRASAMPLE_UNASSALPHA;
    ok = TIFFSetField(tiff, TIFFTAG_EXTRASAMPLES, std::uint16_t{1}, &extra) == 1;
  }
  if (!ok) fail("header");

  std::vector<unsigned char> row(static_cast<std::size_t>(width) * samples * bytesPerSample);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      for (std::size_t s = 0; s < samples; ++s) {
        const float v = s < channels.size() ? image.at(x, y, channels[s]) : alphaChannel >= 0 ? image.at(x, y, alphaChannel) : 1.0f;
        unsigned char* at = row.data() + (static_cast<std::size_t>(x) * samples + s) * bytesPerSample;
        if (bits == 32) {
          std::memcpy(at, &v, sizeof v);
        } else if (bits == 16) {
          const std::uint16_t code = quantize(v, 16);
          std::memcpy(at, &code, sizeof code);  // native order: libtiff records and swaps as needed
        } else {
          at[0] = static_cast<unsigned char>(quantize(v, 8));
        }
      }
    }
    if (TIFFWriteScanline(tiff, row.data(), static_cast<std::uint32_t>(y), 0) < 0) fail("pixels");
  }
  if (TIFFWriteDirectory(tiff) != 1) fail("directory");
  handle.close();
  return output;
}

void writeTiff(const Image& image, const std::filesystem::path& path, const TiffWriteOptions& options) {
  const std::string bytes = encodeTiff(image, path.string(), options);
  AtomicOutputFile file(path);
  file.write(bytes);
  file.commit();
}

}  // namespace vrf::image
