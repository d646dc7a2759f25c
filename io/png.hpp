#pragma once
// PNG files for screenshots and golden images. libpng at zlib level 6: about 4x faster than
// stb_image_write and smaller files. Writes go through io/atomic_file.hpp.
#include <cstdint>
#include <string>
#include <vector>

namespace ta::io {

// 8-bit RGBA, rows top to bottom, width*height*4 bytes.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;

  bool empty() const { return width <= 0 || height <= 0; }
  uint8_t* pixel(int x, int y) { return rgba.data() + (size_t(y) * width + x) * 4; }
  const uint8_t* pixel(int x, int y) const { return rgba.data() + (size_t(y) * width + x) * 4; }
};

// Reverses the row order in place: GL reads bottom-left first, images go top to bottom.
void flipRowsVertically(Image& image);

struct PngOptions {
  int compressionLevel = 6;  // zlib 0..9
  bool alpha = false;        // false: drop the alpha channel (screenshots are opaque)
};

// Atomic: the previous file stays intact if the write fails. Throws std::runtime_error naming path.
void writePng(const std::string& path, const Image& image, const PngOptions& options = {});

// Any 8-bit or 16-bit PNG, converted to RGBA8. Throws InputError naming the path on bad input.
Image readPng(const std::string& path);

}  // namespace ta::io
