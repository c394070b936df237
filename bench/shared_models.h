// The shared models (../shared/models) the benchmarks that cover "every model" run.
#pragma once

#include <string>
#include <vector>

// The shared models every "all models" benchmark runs (bench_octahedral, bench_sparse), in its tables' order:
// static, skinned, morphing, scans, foliage, alpha; animated ones in their rest pose.
inline std::vector<std::string> sharedModelPaths() {
    const std::string m = IMPOSTOR_MODELS_DIR;
    return {m + "/Duck.glb", m + "/Box.glb", m + "/FlightHelmet/FlightHelmet.gltf", m + "/Fox.glb",
            m + "/RiggedFigure.glb", m + "/SimpleSkin.gltf", m + "/BoxAnimated.glb", m + "/AnimatedMorphCube.glb",
            m + "/MorphPrimitivesTest/MorphPrimitivesTest.gltf", m + "/bun_zipper.ply", m + "/bunny_closed.off",
            m + "/spot/spot_triangulated.obj", m + "/kenney/grass-small.glb", m + "/kenney/grass-trees-tall.glb",
            m + "/AlphaBlendModeTest.glb"};
}
