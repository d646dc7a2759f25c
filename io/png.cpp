#include "io/png.hpp"

#include <png.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace ta::io {
namespace {

// libpng reports errors through longjmp by default; turn them into exceptions instead so the
// temporary file is removed and the caller sees a message. Throwing through libpng's C frames is
// fine here: they hold no resources we do not release in the unique_ptr deleters below.
[[noreturn]] void pngError(png_structp png, png_const_charp message) {
  auto* where = static_cast<const std::string*>(png_get_error_ptr(png));
  throw std::runtime_error((where ? *where + ": " : std::string()) + message);
}
void pngWarning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};

}  // namespace

void writePng(const std::string& path, const Image& image, const PngOptions& options) {
  if (image.empty() || image.rgba.size() != size_t(image.width) * image.height * 4)
    throw std::runtime_error("cannot write " + path + ": image is empty or its size is wrong");
  writeViaTemporary(path, [&](const std::string& temp) {
    std::unique_ptr<FILE, FileCloser> file(std::fopen(temp.c_str(), "wb"));
    if (!file) throw std::runtime_error("cannot write " + path + ": cannot create temporary file");
    const std::string where = "cannot write " + path;
    png_structp png = png_create_write_struct(
        PNG_LIBPNG_VER_STRING, const_cast<std::string*>(&where), pngError, pngWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    struct Cleanup {
      png_structp& png;
      png_infop& info;
      ~Cleanup() { png_destroy_write_struct(&png, &info); }
    } cleanup{png, info};
    if (!png || !info) throw std::runtime_error(where + ": out of memory");
    png_init_io(png, file.get());
    png_set_compression_level(png, options.compressionLevel);
    // Screenshots are smooth UI images: the Sub/Up filters compress them well and fast.
    png_set_filter(png, 0, PNG_FILTER_SUB | PNG_FILTER_UP);
    png_set_IHDR(png, info, image.width, image.height, 8,
                 options.alpha ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (!options.alpha) png_set_filler(png, 0, PNG_FILLER_AFTER);  // strip the 4th byte
    for (int y = 0; y < image.height; ++y)
      png_write_row(png, const_cast<png_bytep>(image.pixel(0, y)));
    png_write_end(png, nullptr);
    if (std::fflush(file.get()) != 0) throw std::runtime_error(where + ": short write");
  });
}

Image readPng(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  const std::string bytes = readFile(path, kMaxInputBytes, "PNG image");
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size()))
    throw InputError(path, std::string("not a readable PNG file (") + img.message + ")");
  img.format = PNG_FORMAT_RGBA;
  Image out;
  out.width = int(img.width);
  out.height = int(img.height);
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) {
    const std::string message = img.message;
    png_image_free(&img);
    throw InputError(path, "corrupt PNG data (" + message + ")");
  }
  return out;
}

void flipRowsVertically(Image& image) {
  const size_t stride = size_t(image.width) * 4;
  std::vector<uint8_t> row(stride);
  for (int y = 0; y < image.height / 2; ++y) {
    uint8_t* a = image.pixel(0, y);
    uint8_t* b = image.pixel(0, image.height - 1 - y);
    std::memcpy(row.data(), a, stride);
    std::memcpy(a, b, stride);
    std::memcpy(b, row.data(), stride);
  }
}

}  // namespace ta::io
