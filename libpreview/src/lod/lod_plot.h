// lod.svg: what `impostor lod` measured, as a picture. Left, the crowd's frame time per candidate against
// screen size; right, its error (1 - worst IoU over the views) against screen size with the IoU the target
// asks there. Both axes logarithmic; a filled marker meets the whole target at that size, an open one does
// not; the level chosen at each size is ringed. Read from lod.json's report, nothing else.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace libpreview {

std::string lodPlotSvg(const nlohmann::json& report);

}  // namespace libpreview
