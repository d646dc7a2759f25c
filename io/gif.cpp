#include "io/gif.hpp"

#include <gif_lib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace ta::io {
namespace {

constexpr int kTransparent = 255;

struct Palette {
  std::vector<GifColorType> colours;
  std::vector<int16_t> nearest = std::vector<int16_t>(32768, -1);  // per 15-bit colour

  uint8_t index(const uint8_t* p) {
    const int key = (p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3);
    if (nearest[size_t(key)] < 0) {
      int best = 0, bestD = 1 << 30;
      for (size_t i = 0; i < colours.size(); ++i) {
        const int dr = int(colours[i].Red) - p[0], dg = int(colours[i].Green) - p[1],
                  db = int(colours[i].Blue) - p[2];
        const int d = dr * dr + dg * dg + db * db;
        if (d < bestD) bestD = d, best = int(i);
      }
      nearest[size_t(key)] = int16_t(best);
    }
    return uint8_t(nearest[size_t(key)]);
  }
};

// Median cut over a sample of every frame's pixels (see the header).
Palette quantise(const std::vector<Image>& frames, int stride) {
  std::vector<GifByteType> r, g, b;
  for (const Image& f : frames)
    for (size_t i = 0; i < f.rgba.size() / 4; i += size_t(std::max(1, stride))) {
      r.push_back(f.rgba[4 * i]);
      g.push_back(f.rgba[4 * i + 1]);
      b.push_back(f.rgba[4 * i + 2]);
    }
  int size = kTransparent;  // 255 colours; index 255 stays free for transparency
  std::vector<GifColorType> map(256);
  std::vector<GifByteType> out(r.size());
  if (GifQuantizeBuffer(unsigned(r.size()), 1, &size, r.data(), g.data(), b.data(), out.data(),
                        map.data()) == GIF_ERROR)
    throw std::runtime_error("GIF: palette quantisation failed");
  Palette p;
  p.colours.assign(map.begin(), map.begin() + std::min(size, kTransparent));
  // The median cut works on 5 bits a channel: one refinement step moves each colour to the mean
  // of the sampled pixels it stands for, so flat UI colours come out exact.
  std::vector<std::array<double, 4>> sums(p.colours.size(), {0, 0, 0, 0});
  for (size_t i = 0; i < r.size(); ++i) {
    const uint8_t px[3] = {r[i], g[i], b[i]};
    auto& s = sums[p.index(px)];
    s[0] += px[0], s[1] += px[1], s[2] += px[2], s[3] += 1;
  }
  for (size_t c = 0; c < p.colours.size(); ++c)
    if (sums[c][3] > 0)
      p.colours[c] = {GifByteType(std::lround(sums[c][0] / sums[c][3])),
                      GifByteType(std::lround(sums[c][1] / sums[c][3])),
                      GifByteType(std::lround(sums[c][2] / sums[c][3]))};
  std::fill(p.nearest.begin(), p.nearest.end(), int16_t(-1));
  return p;
}

// One stored frame: the changed rectangle of the indexed image and how long it shows.
struct Patch {
  int left = 0, top = 0, width = 0, height = 0;
  std::vector<GifByteType> pixels;
  int delayCs = 0;
};

Patch patchOf(const std::vector<uint8_t>& now, const std::vector<uint8_t>* before, int w, int h) {
  Patch p;
  int x0 = 0, y0 = 0, x1 = w - 1, y1 = h - 1;
  if (before) {
    x0 = w, y0 = h, x1 = -1, y1 = -1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (now[size_t(y) * w + x] != (*before)[size_t(y) * w + x])
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    if (x1 < 0) return p;  // unchanged: width 0
  }
  p.left = x0, p.top = y0, p.width = x1 - x0 + 1, p.height = y1 - y0 + 1;
  p.pixels.reserve(size_t(p.width) * p.height);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const uint8_t v = now[size_t(y) * w + x];
      p.pixels.push_back(before && (*before)[size_t(y) * w + x] == v ? kTransparent : v);
    }
  return p;
}

int appendBytes(GifFileType* gif, const GifByteType* data, int length) {
  static_cast<std::string*>(gif->UserData)
      ->append(reinterpret_cast<const char*>(data), size_t(length));
  return length;
}

void check(int status, GifFileType* gif, const std::string& path) {
  if (status == GIF_ERROR)
    throw std::runtime_error("cannot write " + path + ": " + GifErrorString(gif->Error));
}

void encode(std::string& bytes, const std::vector<Patch>& patches, const Palette& palette, int w,
            int h, bool loop, const std::string& path) {
  int error = 0;
  GifFileType* gif = EGifOpen(&bytes, appendBytes, &error);
  if (!gif) throw std::runtime_error("cannot write " + path + ": " + GifErrorString(error));
  struct Closer {
    GifFileType* g;
    ~Closer() {
      if (g) EGifCloseFile(g, nullptr);
    }
  } closer{gif};
  std::vector<GifColorType> colours = palette.colours;
  colours.resize(256, GifColorType{0, 0, 0});
  ColorMapObject* map = GifMakeMapObject(256, colours.data());
  struct MapFree {
    ColorMapObject* m;
    ~MapFree() { GifFreeMapObject(m); }
  } mapFree{map};
  EGifSetGifVersion(gif, true);
  check(EGifPutScreenDesc(gif, w, h, 8, 0, map), gif, path);
  if (loop) {
    const GifByteType app[] = "NETSCAPE2.0", count[] = {1, 0, 0};
    check(EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE), gif, path);
    check(EGifPutExtensionBlock(gif, 11, app), gif, path);
    check(EGifPutExtensionBlock(gif, 3, count), gif, path);
    check(EGifPutExtensionTrailer(gif), gif, path);
  }
  for (const Patch& p : patches) {
    GraphicsControlBlock gcb{};
    gcb.DisposalMode = DISPOSE_DO_NOT;
    gcb.DelayTime = p.delayCs;
    gcb.TransparentColor = kTransparent;
    GifByteType ext[4];
    EGifGCBToExtension(&gcb, ext);
    check(EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, 4, ext), gif, path);
    check(EGifPutImageDesc(gif, p.left, p.top, p.width, p.height, false, nullptr), gif, path);
    for (int y = 0; y < p.height; ++y)
      check(EGifPutLine(gif, const_cast<GifByteType*>(p.pixels.data() + size_t(y) * p.width),
                        p.width),
            gif, path);
  }
  closer.g = nullptr;
  if (EGifCloseFile(gif, &error) == GIF_ERROR)
    throw std::runtime_error("cannot write " + path + ": " + GifErrorString(error));
}

struct ReadCursor {
  const std::string& bytes;
  size_t at = 0;
};

int readBytes(GifFileType* gif, GifByteType* out, int length) {
  auto* c = static_cast<ReadCursor*>(gif->UserData);
  const size_t n = std::min(size_t(std::max(length, 0)), c->bytes.size() - c->at);
  std::memcpy(out, c->bytes.data() + c->at, n);
  c->at += n;
  return int(n);
}

// Draws saved image `i` of `gif` over `canvas`.
void composite(const GifFileType* gif, int i, Image& canvas, int& delayCs) {
  const SavedImage& im = gif->SavedImages[i];
  GraphicsControlBlock gcb{};
  gcb.TransparentColor = NO_TRANSPARENT_COLOR;
  DGifSavedExtensionToGCB(const_cast<GifFileType*>(gif), i, &gcb);
  delayCs = gcb.DelayTime;
  const ColorMapObject* map = im.ImageDesc.ColorMap ? im.ImageDesc.ColorMap : gif->SColorMap;
  for (int y = 0; y < im.ImageDesc.Height; ++y)
    for (int x = 0; x < im.ImageDesc.Width; ++x) {
      const int v = im.RasterBits[size_t(y) * im.ImageDesc.Width + x];
      const int cx = im.ImageDesc.Left + x, cy = im.ImageDesc.Top + y;
      if (v == gcb.TransparentColor || !map || v >= map->ColorCount || cx >= canvas.width ||
          cy >= canvas.height)
        continue;
      uint8_t* p = canvas.pixel(cx, cy);
      p[0] = map->Colors[v].Red, p[1] = map->Colors[v].Green, p[2] = map->Colors[v].Blue;
      p[3] = 255;
    }
}

}  // namespace

GifFrames readGif(const std::string& path) {
  const std::string bytes = readFile(path, kMaxInputBytes, "GIF image");
  ReadCursor cursor{bytes};
  int error = 0;
  GifFileType* gif = DGifOpen(&cursor, readBytes, &error);
  if (!gif) throw InputError(path, std::string("a GIF file (") + GifErrorString(error) + ")");
  struct Closer {
    GifFileType* g;
    ~Closer() { DGifCloseFile(g, nullptr); }
  } closer{gif};
  if (DGifSlurp(gif) == GIF_ERROR)
    throw InputError(path, std::string("GIF data (") + GifErrorString(gif->Error) + ")");
  GifFrames out;
  Image canvas;
  canvas.width = gif->SWidth;
  canvas.height = gif->SHeight;
  canvas.rgba.assign(size_t(canvas.width) * canvas.height * 4, 0);
  for (int i = 0; i < gif->ImageCount; ++i) {
    int delay = 0;
    composite(gif, i, canvas, delay);
    out.frames.push_back(canvas);
    out.delaysCs.push_back(delay);
  }
  return out;
}

GifStats writeGif(const std::string& path, const std::vector<Image>& frames,
                  const GifOptions& options) {
  if (frames.empty() || frames.front().empty())
    throw std::invalid_argument("writeGif: no frames for " + path);
  const int w = frames.front().width, h = frames.front().height;
  for (const Image& f : frames)
    if (f.width != w || f.height != h || f.rgba.size() != size_t(w) * h * 4)
      throw std::invalid_argument("writeGif: frames of different sizes for " + path);
  Palette palette = quantise(frames, options.sampleStride);
  // Frame k shows from round(k * 100 / fps) centiseconds on: delays add up without drift.
  auto startCs = [&](size_t k) { return int(std::lround(double(k) * 100.0 / options.fps)); };
  std::vector<Patch> patches;
  std::vector<uint8_t> before, now(size_t(w) * h);
  for (size_t k = 0; k < frames.size(); ++k) {
    for (size_t i = 0; i < now.size(); ++i)
      now[i] = palette.index(frames[k].rgba.data() + 4 * i);
    Patch p = patchOf(now, k ? &before : nullptr, w, h);
    const int delay = startCs(k + 1) - startCs(k);
    if (p.width == 0)
      patches.back().delayCs += delay;
    else
      patches.push_back(std::move(p)), patches.back().delayCs = delay;
    std::swap(before, now);
    now.resize(size_t(w) * h);
  }
  std::string bytes;
  encode(bytes, patches, palette, w, h, options.loop, path);
  writeFileAtomically(path, bytes);
  return {bytes.size(), int(palette.colours.size()), int(patches.size())};
}

}  // namespace ta::io
