#include "libbake/error.h"

namespace libbake {

const char* errorCodeName(ErrorCode code) {
    switch (code) {
        case ErrorCode::Usage:
            return "usage";
        case ErrorCode::InputMissing:
            return "input-missing";
        case ErrorCode::InputCorrupt:
            return "input-corrupt";
        case ErrorCode::UnsupportedFormat:
            return "unsupported-format";
        case ErrorCode::BadGeometry:
            return "bad-geometry";
        case ErrorCode::TooLarge:
            return "too-large";
        case ErrorCode::OutputFailed:
            return "output-failed";
        case ErrorCode::BadAtlas:
            return "bad-atlas";
        case ErrorCode::Internal:
            return "internal";
        case ErrorCode::GlUnavailable:
            return "gl-unavailable";
    }
    return "unknown";
}

}  // namespace libbake
