#include "libbake/atlas.h"

namespace libbake {

const char* version() {
    return IMPOSTOR_VERSION;
}

}  // namespace libbake
