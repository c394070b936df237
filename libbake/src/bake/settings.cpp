// The bake's settings checked before any work: ranges, and the memory the bake will hold at its peak.
#include "stages.h"

namespace libbake {

namespace {

void checkRanges(const BakeSettings& s) {
    auto usage = [](const std::string& why) { throw Error(ErrorCode::Usage, "", why); };
    if (s.resolution < 1 || s.resolution > 16384)
        usage("resolution " + std::to_string(s.resolution) + " is out of range (1 to 16384)");
    if (s.layers && (*s.layers < 2 || *s.layers > 64 || *s.layers % 2))
        usage("layers " + std::to_string(*s.layers) + " must be auto or an even count from 2 to 64");
    if (s.max_layers < 2 || s.max_layers > 64 || s.max_layers % 2)
        usage("the layer cap " + std::to_string(s.max_layers) + " must be an even count from 2 to 64");
    if (s.axis && (*s.axis < 0 || *s.axis > 2)) usage("axis must be auto, x, y or z");
    if (s.axes_count && (*s.axes_count < 1 || *s.axes_count > 3)) usage("the axis count must be auto, 1, 2 or 3");
    if (s.axes_list.size() > 3) usage("at most three bake axes (x, y, z)");
    for (size_t k = 0; k < s.axes_list.size(); ++k) {
        if (s.axes_list[k] < 0 || s.axes_list[k] > 2) usage("bake axes must be x, y or z");
        for (size_t j = 0; j < k; ++j)
            if (s.axes_list[j] == s.axes_list[k])
                usage(std::string("the axis list names ") + axisName(s.axes_list[k]) + " twice");
    }
    if (!s.axes_list.empty() && s.axis && *s.axis != s.axes_list.front())
        usage(std::string("the primary axis ") + axisName(*s.axis) + " is not the first of the axis list " +
              axesName(s));
    if (!(s.low_density_limit >= 0.0 && s.low_density_limit <= 1.0))
        usage("the low-density share must be 0 to 1");
    if (!(s.shell_thickness > 0.0f) || s.shell_thickness > 64.0f)
        usage("shell thickness must be above 0 and at most 64 texels");
    // The volume's half size is R / (1 - 2 padding / resolution): the padding must leave texels inside.
    if (s.padding_texels < 1 || int64_t(s.padding_texels) * 2 >= int64_t(s.resolution))
        usage("padding of " + std::to_string(s.padding_texels) + " texels does not fit resolution " +
              std::to_string(s.resolution));
}



}  // namespace

// The memory guard for `axes` layer stacks per frame.
void detail::checkBakeMemory(const BakeSettings& s, int frames, int axes) {
    const uint64_t need = estimateBakeBytes(s, frames, axes), have = availableMemoryBytes();
    if (need > have / 10 * 8)
        throw Error(ErrorCode::TooLarge, "",
                    "a " + std::to_string(s.resolution) + "^2 bake" +
                        (axes > 1 ? " along " + std::to_string(axes) + " axes" : std::string()) +
                        (frames > 1 ? " of " + std::to_string(frames) + " frames" : std::string()) +
                        " with up to " + std::to_string(s.layers.value_or(s.max_layers)) +
                        " layers needs about " + std::to_string(need >> 20) + " MiB; " +
                        std::to_string(have >> 20) +
                        " MiB are available (lower the resolution or the layer cap" +
                        (frames > 1 ? std::string(", or bake fewer frames)") : std::string(")")));
}


uint64_t estimateBakeBytes(const BakeSettings& s, int frames, int axes) {
    const uint64_t texels = uint64_t(s.resolution) * uint64_t(s.resolution);
    const uint64_t cap = uint64_t(s.layers.value_or(s.max_layers));
    // Intervals held while tracing (assume the cap is reached), the layer stack, the encoded images.
    const uint64_t tracing = texels * (cap / 2) * sizeof(detail::StoredInterval) + texels * sizeof(uint16_t);
    const uint64_t stack = texels * cap * (sizeof(float) + sizeof(glm::vec3) + sizeof(glm::vec4));
    const uint64_t images = texels * cap * 16;
    return ((tracing + stack) * uint64_t(std::max(frames, 1)) + images * uint64_t(std::max(frames, 1))) *
           uint64_t(std::max(axes, 1));
}

void validateSettings(const BakeSettings& s, int frames) {
    checkRanges(s);
    // Auto axes are checked again once chosen (the count is known only then).
    detail::checkBakeMemory(s, frames, s.axes_list.empty() ? s.axes_count.value_or(1) : int(s.axes_list.size()));
}

}  // namespace libbake
