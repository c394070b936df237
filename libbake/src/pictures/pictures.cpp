// Pictures for people (see pictures.h).
#include "libbake/pictures.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "libbake/atomic_write.h"
#include "libbake/encoding.h"
#include "libbake/error.h"

namespace libbake {

std::vector<uint8_t> toSrgb8(const libtrace::GBuffer& f, const glm::vec3& bg) {
    std::vector<uint8_t> out(f.size() * 3);
    for (size_t i = 0; i < f.size(); ++i)
        for (int c = 0; c < 3; ++c)
            out[i * 3 + size_t(c)] =
                toUnorm8(linearToSrgb(f.covered[i] || f.color[i] != glm::vec3(0.0f) ? f.color[i][c] : bg[c]));
    return out;
}

bool drawLabel(std::vector<uint8_t>& rgb, int width, int height, int x, int y, const std::string& text,
               int size) {
    OIIO::ImageBuf buf(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8), rgb.data());
    const float shadow[3] = {0.0f, 0.0f, 0.0f}, white[3] = {1.0f, 1.0f, 1.0f};
    if (!OIIO::ImageBufAlgo::render_text(buf, x + 1, y + 1, text, size, "DejaVuSans", shadow)) return false;
    OIIO::ImageBufAlgo::render_text(buf, x, y, text, size, "DejaVuSans", white);
    return true;
}

bool writeAnimation(const std::string& path, int width, int height,
                    const std::vector<std::vector<uint8_t>>& frames, double fps) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out || !out->supports("multiimage") || frames.empty()) return false;
    std::vector<OIIO::ImageSpec> specs(frames.size(),
                                       OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8));
    for (auto& sp : specs) {
        sp.attribute("FramesPerSecond", OIIO::TypeRational,
                     std::vector<int>{int(std::round(fps * 100)), 100}.data());
        sp.attribute("oiio:LoopCount", 0);
    }
    writeFileAtomically(path, [&](const std::string& tmp) {
        bool ok = out->open(tmp, int(specs.size()), specs.data());
        for (size_t k = 0; k < frames.size() && ok; ++k) {
            if (k > 0) ok = out->open(tmp, specs[k], OIIO::ImageOutput::AppendSubimage);
            ok = ok && out->write_image(OIIO::TypeDesc::UINT8, frames[k].data());
        }
        ok = out->close() && ok;
        if (!ok) throw Error(ErrorCode::OutputFailed, path, "cannot write the animation: " + out->geterror());
    });
    return true;
}

void writePicture(const std::string& path, int width, int height, int channels,
                  const std::vector<uint8_t>& pixels) {
    writeFileAtomically(path, [&](const std::string& tmp) {
        OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
        spec.attribute("oiio:UnassociatedAlpha", 1);  // the pixels as given, never divided by alpha
        OIIO::ImageBuf buf(spec, const_cast<uint8_t*>(pixels.data()));
        if (!buf.write(tmp)) throw Error(ErrorCode::OutputFailed, path, "cannot write: " + buf.geterror());
    });
}

void writeDepthImage(const std::string& path, int width, int height, const std::vector<float>& depth) {
    writeFileAtomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(path);
        OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::FLOAT);
        spec.channelnames = {"Z"};
        if (!out || !out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, depth.data()) ||
            !out->close())
            throw Error(ErrorCode::OutputFailed, path, "cannot write the depth image");
    });
}

std::vector<uint8_t> dropAlpha(const std::vector<uint8_t>& rgba) {
    std::vector<uint8_t> rgb(rgba.size() / 4 * 3);
    for (size_t i = 0; i < rgba.size() / 4; ++i)
        for (size_t c = 0; c < 3; ++c) rgb[i * 3 + c] = rgba[i * 4 + c];
    return rgb;
}

PictureGrid::PictureGrid(int count, int cell_width, int cell_height)
    : cols_(std::max(1, int(std::ceil(std::sqrt(double(std::max(count, 1))))))),
      rows_((std::max(count, 1) + cols_ - 1) / cols_),
      cw_(cell_width),
      ch_(cell_height),
      rgb_(size_t(width()) * size_t(height()) * 3, 10) {}

void PictureGrid::place(int k, const std::vector<uint8_t>& pixels, int channels, const std::string& label) {
    std::vector<uint8_t> cell = channels == 4 ? dropAlpha(pixels) : pixels;
    drawLabel(cell, cw_, ch_, 6, std::max(14, ch_ / 18) + 4, label, std::max(10, ch_ / 18));
    const int cx = k % cols_, cy = k / cols_;
    for (int y = 0; y < ch_; ++y)
        std::copy_n(&cell[size_t(y) * size_t(cw_) * 3], size_t(cw_) * 3,
                    &rgb_[(size_t(cy * ch_ + y) * size_t(width()) + size_t(cx * cw_)) * 3]);
}

}  // namespace libbake

namespace libbake {

namespace {

// The heat ramp at t in [0, 1]: dark blue, red, yellow, white.
void heatColour(double t, uint8_t* rgb) {
    static const double stops[4][3] = {{0.10, 0.10, 0.45}, {0.85, 0.10, 0.10}, {1.0, 0.85, 0.10}, {1.0, 1.0, 1.0}};
    t = std::clamp(t, 0.0, 1.0) * 3.0;
    const int i = std::min(2, int(t));
    const double f = t - i;
    for (int c = 0; c < 3; ++c) rgb[c] = uint8_t(std::lround(255.0 * (stops[i][c] * (1.0 - f) + stops[i + 1][c] * f)));
}

}  // namespace

std::vector<uint8_t> heatMap(const std::vector<uint32_t>& counts, int width, int height, uint32_t scale) {
    std::vector<uint8_t> rgb(size_t(width) * size_t(height) * 3, 0);
    const double top = std::log(double(std::max<uint32_t>(scale, 2)));
    for (size_t i = 0; i < counts.size() && i < size_t(width) * size_t(height); ++i)
        if (counts[i] > 0) heatColour(std::log(double(counts[i])) / top, &rgb[i * 3]);
    const int bar = std::min(height, std::max(8, height / 16));
    for (int y = height - bar; y < height; ++y)
        for (int x = 0; x < width; ++x) heatColour(width > 1 ? double(x) / double(width - 1) : 1.0,
                                                   &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3]);
    return rgb;
}

}  // namespace libbake
