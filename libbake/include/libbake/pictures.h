// Pictures for people: PNGs (or any format OpenImageIO writes), labelled grids of views, animated GIFs,
// depth images. Every file is written under a temporary name and renamed when complete.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "libtrace/reference_render.h"

namespace libbake {

// Writes an sRGB RGB8 or RGBA8 image (Error OutputFailed naming `path`).
void writePicture(const std::string& path, int width, int height, int channels,
                  const std::vector<uint8_t>& pixels);
// Writes one float channel "Z" (a window depth) as OpenEXR, or whatever float format `path` names.
void writeDepthImage(const std::string& path, int width, int height, const std::vector<float>& depth);
// Draws `text` into an RGB8 picture at (x, y) with a shadow (a system font through OpenImageIO); false
// when no font could be found (the picture is left as it was).
bool drawLabel(std::vector<uint8_t>& rgb, int width, int height, int x, int y, const std::string& text,
               int size);
// Frames of an animation (sRGB RGB8, same size) as one animated GIF through OpenImageIO; false when this
// OpenImageIO has no GIF writer (nothing is written then).
bool writeAnimation(const std::string& path, int width, int height,
                    const std::vector<std::vector<uint8_t>>& frames, double fps);
// A linear RGB frame as sRGB RGB8 (background where nothing is covered).
std::vector<uint8_t> toSrgb8(const libtrace::GBuffer& f, const glm::vec3& background);
// Counts per pixel (fetches, steps) as an RGB8 heat map: black for 0, then dark blue, red, yellow and
// white at `scale` and above (a logarithmic ramp from 1, so both a few and a thousand read apart). With a
// bar at the bottom edge (a sixteenth of the height, at least 8 rows) showing the ramp from 1 to `scale`.
std::vector<uint8_t> heatMap(const std::vector<uint32_t>& counts, int width, int height, uint32_t scale);
// The RGB of an RGBA8 picture.
std::vector<uint8_t> dropAlpha(const std::vector<uint8_t>& rgba);

// `count` equal cells in the most square grid of columns x rows, each with a label in its corner: the
// contact sheets of `impostor preview`.
class PictureGrid {
  public:
    PictureGrid(int count, int cell_width, int cell_height);
    // Cell k (row-major) from an RGBA8 or RGB8 picture of the cell's size, labelled.
    void place(int k, const std::vector<uint8_t>& pixels, int channels, const std::string& label);
    int width() const { return cols_ * cw_; }
    int height() const { return rows_ * ch_; }
    const std::vector<uint8_t>& rgb() const { return rgb_; }
    void write(const std::string& path) const { writePicture(path, width(), height(), 3, rgb_); }

  private:
    int cols_, rows_, cw_, ch_;
    std::vector<uint8_t> rgb_;
};

}  // namespace libbake
