// consumer MESH OUT_DIR: load -> bake -> write through the installed library, then read the atlas back.
#include <cstdio>

#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/error.h"
#include "libbake/load_mesh.h"

int main(int argc, char** argv) {
    if (argc != 3) return 2;
    try {
        const libbake::LoadedMesh mesh = libbake::loadMesh(argv[1]);
        libbake::BakeSettings settings;
        settings.resolution = 64;
        const libbake::BakeResult result = libbake::bake(mesh.mesh, settings);
        libbake::writeAtlas(argv[2], result, settings, libbake::describeSource(argv[1]));
        const libbake::Atlas atlas = libbake::readAtlas(argv[2]);
        std::printf("baked %zu triangles: %d^2, %d layers along %s, version %s\n", mesh.mesh.triangleCount(),
                    atlas.resolution, atlas.primary().layers, libbake::axisName(int(atlas.axis())), libbake::version());
        return atlas.resolution == 64 && atlas.primary().layers >= 2 ? 0 : 1;
    } catch (const libbake::Error& e) {
        std::fprintf(stderr, "consumer: %s\n", e.describe().c_str());
        return 1;
    }
}
