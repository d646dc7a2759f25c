#pragma once
// Animated GIF files (giflib) for `touchaffect screenshot --animate`: captures of a trial's
// playback or of the live demo small enough for a slide or a README.
//
// Palette: one global palette of up to 255 colours for the whole animation, chosen by giflib's
// median-cut quantiser (GifQuantizeBuffer, Heckbert's algorithm on 5 bits a channel) from a sample
// of every frame's pixels, each colour then moved to the mean of the sampled pixels nearest to it
// (the median cut keeps 5 bits a channel; this makes flat colours exact); each pixel takes its
// nearest palette colour (squared RGB distance, memoised per 15-bit colour). No dithering: the
// views are flat UI colours and text, which dithering would only make noisier and larger. Index 255
// is transparent: each frame after the first stores only the rectangle that changed, with unchanged
// pixels transparent, and frames identical to the previous one only lengthen its delay.
#include <string>
#include <vector>

#include "io/png.hpp"

namespace ta::io {

struct GifOptions {
  double fps = 10;       // frames per second of `frames`
  int sampleStride = 7;  // every Nth pixel of every frame feeds the quantiser
  bool loop = true;      // repeat forever (NETSCAPE2.0 extension)
};

struct GifStats {
  size_t bytes = 0;
  int colours = 0;
  int framesStored = 0;  // after merging identical frames
};

// Same-sized RGBA frames, top row first. Atomic (io/atomic_file). Throws std::runtime_error
// naming `path` on failure, std::invalid_argument on empty or mismatched frames.
GifStats writeGif(const std::string& path, const std::vector<Image>& frames,
                  const GifOptions& options = {});

// Every frame of a GIF composited as a viewer shows it (frames drawn over the previous ones,
// transparent pixels keeping them), RGBA, and each frame's delay in centiseconds. Throws
// InputError naming `path` when it is not a readable GIF.
struct GifFrames {
  std::vector<Image> frames;
  std::vector<int> delaysCs;
};
GifFrames readGif(const std::string& path);

}  // namespace ta::io
