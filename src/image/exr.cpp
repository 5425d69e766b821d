#include "vrf/image/exr.h"

#include <Imath/ImathBox.h>
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <OpenEXR/IexBaseExc.h>

#include <algorithm>
#include <cstring>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"

namespace vrf::image {
namespace {

// OpenEXR writes its line-offset table on destruction and swallows errors there, so the file is
// built in memory and handed to AtomicOutputFile, which reports every write, fsync and rename.
class MemoryOutput final : public Imf::OStream {
 public:
  explicit MemoryOutput(const std::string& name) : Imf::OStream(name.c_str()) {}
  void write(const char c[], int n) override {
    const auto count = static_cast<std::size_t>(n);
    if (position_ + count > bytes_.size()) bytes_.resize(position_ + count);
    std::memcpy(bytes_.data() + position_, c, count);
    position_ += count;
  }
  std::uint64_t tellp() override { return position_; }
  void seekp(std::uint64_t position) override { position_ = static_cast<std::size_t>(position); }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
  std::size_t position_ = 0;
};

// Reads from bytes already in memory; running past the end is what a truncated file looks like.
class MemoryInput final : public Imf::IStream {
 public:
  MemoryInput(std::string_view bytes, const std::string& name) : Imf::IStream(name.c_str()), bytes_(bytes) {}
  bool read(char c[], int n) override {
    const auto count = static_cast<std::size_t>(n);
    if (n < 0 || position_ > bytes_.size() || count > bytes_.size() - position_)
      throw Iex::InputExc("unexpected end of file (truncated?)");
    std::memcpy(c, bytes_.data() + position_, count);
    position_ += count;
    return position_ < bytes_.size();
  }
  std::uint64_t tellg() override { return position_; }
  void seekg(std::uint64_t position) override { position_ = static_cast<std::size_t>(position); }

 private:
  std::string_view bytes_;
  std::size_t position_ = 0;
};

bool isRgba(std::string_view name) {
  return std::find(kRgbaChannels.begin(), kRgbaChannels.end(), name) != kRgbaChannels.end();
}

Imf::Compression toImf(ExrCompression compression) {
  switch (compression) {
    case ExrCompression::None: return Imf::NO_COMPRESSION;
    case ExrCompression::Zip: return Imf::ZIP_COMPRESSION;
    case ExrCompression::Piz: return Imf::PIZ_COMPRESSION;
  }
  throw InternalError("unknown EXR compression");
}

// Runs `body`, turning any library exception into a one-line InputError naming `source`.
template <class Body>
auto atLibraryBorder(std::string_view source, std::string_view what, Body&& body) {
  try {
    return body();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throwInputError(source, "", std::string(what) + ": " + e.what());
  }
}

Imf::Header makeHeader(const Image& image, const ExrOptions& options) {
  Imf::Header header(image.width(), image.height());
  header.compression() = toImf(options.compression);
  const Imf::PixelType rgbaType = options.rgbaType == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;
  for (const std::string& name : image.channelNames())
    header.channels().insert(name, Imf::Channel(isRgba(name) ? rgbaType : Imf::FLOAT));
  if (options.chromaticities) Imf::addChromaticities(header, Imf::Chromaticities());  // Rec.709 = sRGB
  for (const auto& [name, value] : options.attributes) header.insert(name, Imf::StringAttribute(value));
  return header;
}

std::vector<std::string> channelOrder(const Imf::ChannelList& channels, std::string_view source) {
  std::vector<std::string> names;
  for (const std::string& name : kRgbaChannels)
    if (channels.findChannel(name) != nullptr) names.push_back(name);
  for (auto it = channels.begin(); it != channels.end(); ++it) {
    if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
      throwInputError(source, std::string("channel ") + it.name(), "subsampled channels are not supported");
    if (!isRgba(it.name())) names.emplace_back(it.name());
  }
  return names;
}

ExrAttributes stringAttributes(const Imf::Header& header) {
  ExrAttributes attributes;
  for (auto it = header.begin(); it != header.end(); ++it)
    if (const auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
      attributes[it.name()] = text->value();
  return attributes;
}

}  // namespace

std::string encodeExr(const Image& image, std::string_view name, const ExrOptions& options) {
  if (image.width() < 1 || image.height() < 1 || image.channelCount() < 1)
    throw InternalError(std::string(name) + ": cannot write an empty image");
  return atLibraryBorder(name, "cannot encode EXR", [&] {
    MemoryOutput stream{std::string(name)};
    {
      const Imf::Header header = makeHeader(image, options);
      Imf::OutputFile file(stream, header);
      Imf::FrameBuffer frame;
      std::vector<std::vector<Imath::half>> halves;  // OpenEXR does not convert float to half on output
      halves.reserve(static_cast<std::size_t>(image.channelCount()));
      const auto width = static_cast<std::size_t>(image.width());
      for (int c = 0; c < image.channelCount(); ++c) {
        const std::string& channelName = image.channelNames()[static_cast<std::size_t>(c)];
        const auto plane = image.plane(c);
        if (header.channels()[channelName].type == Imf::HALF) {
          halves.emplace_back(plane.begin(), plane.end());  // rounds to nearest
          frame.insert(channelName, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.back().data()),
                                        sizeof(Imath::half), sizeof(Imath::half) * width));
        } else {
          // OpenEXR only reads through this pointer when writing.
          char* base = reinterpret_cast<char*>(const_cast<float*>(plane.data()));
          frame.insert(channelName, Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * width));
        }
      }
      file.setFrameBuffer(frame);
      file.writePixels(image.height());
    }  // the destructor writes the line-offset table
    return stream.take();
  });
}

void writeExr(const Image& image, const std::filesystem::path& path, const ExrOptions& options) {
  const std::string bytes = encodeExr(image, path.string(), options);
  AtomicOutputFile file(path);
  file.write(bytes);
  file.commit();
}

Image decodeExr(std::string_view bytes, std::string_view source, ExrAttributes* attributes) {
  return atLibraryBorder(source, "cannot read EXR", [&] {
    // Bound what an untrusted header may make OpenEXR allocate before we see its size.
    Imf::Header::setMaxImageSize(static_cast<int>(kMaxImageDimension), static_cast<int>(kMaxImageDimension));
    Imf::Header::setMaxTileSize(static_cast<int>(kMaxImageDimension), static_cast<int>(kMaxImageDimension));
    MemoryInput stream(bytes, std::string(source));
    Imf::InputFile file(stream);
    const Imath::Box2i window = file.header().dataWindow();
    const std::int64_t width = std::int64_t{window.max.x} - window.min.x + 1;
    const std::int64_t height = std::int64_t{window.max.y} - window.min.y + 1;
    const std::vector<std::string> names = channelOrder(file.header().channels(), source);
    requireSaneImageSize(source, width, height, static_cast<std::int64_t>(names.size()));
    if (!file.isComplete()) throwInputError(source, "", "incomplete EXR file (truncated?)");

    Image image(static_cast<int>(width), static_cast<int>(height), names);
    Imf::FrameBuffer frame;
    for (int c = 0; c < image.channelCount(); ++c)
      frame.insert(names[static_cast<std::size_t>(c)],
                   Imf::Slice::Make(Imf::FLOAT, image.plane(c).data(), window, sizeof(float),
                                    sizeof(float) * static_cast<std::size_t>(width)));
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
    if (attributes != nullptr) *attributes = stringAttributes(file.header());
    return image;
  });
}

Image readExr(const std::filesystem::path& path, ExrAttributes* attributes) {
  return decodeExr(readWholeFile(path), path.string(), attributes);
}

}  // namespace vrf::image
