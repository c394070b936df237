#include "libbake/environment.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>

#include "libbake/encoding.h"
#include "libbake/error.h"
#include "libbake/input_file.h"
#include "system/library_chatter.h"

namespace libbake {

std::shared_ptr<const libtrace::EnvironmentMap> loadEnvironment(const std::string& path) {
    InputRules rules;
    rules.what = "environment image";
    checkInputFile(path, rules);
    std::string why;
    auto in = detail::withoutLibraryChatter([&] {
        auto opened = OIIO::ImageInput::open(path);
        if (!opened) why = OIIO::geterror();
        return opened;
    });
    if (!in) throw Error(ErrorCode::InputCorrupt, path, "not a readable image" + (why.empty() ? std::string() : ": " + why));
    in->threads(1);  // decoded here, so its errors are the ones geterror() returns
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 || spec.depth != 1)
        throw Error(ErrorCode::InputCorrupt, path, "not a 2D image");
    if (spec.width > 8192 || spec.height > 4096)
        throw Error(ErrorCode::TooLarge, path,
                    std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                        " exceeds the 8192 x 4096 an environment may have");
    const int w = spec.width, h = spec.height, c = spec.nchannels;
    std::vector<float> px(size_t(w) * size_t(h) * size_t(c));
    const bool read = detail::withoutLibraryChatter([&] {
        const bool ok = in->read_image(0, 0, 0, c, OIIO::TypeDesc::FLOAT, px.data());
        if (!ok) why = in->geterror();
        in->close();
        in->geterror();
        OIIO::geterror();
        return ok;
    });
    if (!read) throw Error(ErrorCode::InputCorrupt, path, "cannot read its pixels" + (why.empty() ? std::string() : ": " + why));
    const std::string space = spec.get_string_attribute("oiio:ColorSpace");
    const bool integer =
        spec.format.basetype == OIIO::TypeDesc::UINT8 || spec.format.basetype == OIIO::TypeDesc::UINT16;
    const bool srgb = integer && space != "linear" && space != "Linear" && space != "lin_srgb";
    auto map = std::make_shared<libtrace::EnvironmentMap>();
    map->width = w;
    map->height = h;
    map->texels.resize(size_t(w) * size_t(h));
    for (size_t i = 0; i < map->texels.size(); ++i) {
        glm::vec3 v;
        for (int k = 0; k < 3; ++k) v[k] = px[i * size_t(c) + size_t(c >= 3 ? k : 0)];
        for (int k = 0; k < 3; ++k) {
            if (!std::isfinite(v[k]) || v[k] < 0.0f) v[k] = 0.0f;
            if (srgb) v[k] = srgbToLinear(v[k]);
        }
        map->texels[i] = v;
    }
    return map;
}

}  // namespace libbake
