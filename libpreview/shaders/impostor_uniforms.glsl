// Impostor shader: the contract between a renderer and the shaders (included by impostor.vert and
// impostor.frag before anything else). Two std140 uniform blocks and a fixed texture unit per sampler; the
// C++ mirror is libpreview/src/shader_contract.h (a struct per block whose size and member offsets are
// checked against the linked program, and the unit table), so a member added here and not there fails at
// link, not on the screen. A port fills the same two blocks and binds the same units.

// GLSL 4.50 names each block's binding and each sampler's unit here; GLSL ES 3.00 (WebGL2) cannot, so there
// a port binds the blocks (glUniformBlockBinding) and sets the units (glUniform1i) to the same numbers.
#ifdef GL_ES
#define IMPOSTOR_BLOCK(n) layout(std140)
#define IMPOSTOR_UNIT(n)
#else
#define IMPOSTOR_BLOCK(n) layout(std140, binding = n)
#define IMPOSTOR_UNIT(n) layout(binding = n)
#endif

// Per draw: the camera, the light and the mode's parameters, the march's settings.
IMPOSTOR_BLOCK(0) uniform ImpostorView {
    mat4 uViewProj;            // world (eye-relative) -> clip
    vec3 uEye;                 // world; the origin when drawing camera-relative
    float uAmbient;            // Lambert's ambient term
    vec3 uViewDir;             // world, unit: the camera's forward (orthographic rays)
    bool uOrtho;
    vec3 uLight;               // towards the light, world, unit
    float uIor;                // translucent: index of refraction inside the solid
    vec3 uAbsorption;          // translucent: Beer-Lambert coefficient per world unit, per channel
    int uMaxBounces;           // translucent: surface events (refractions, total reflections) at most
    int uLinearSteps;          // linear march: steps through the bounding sphere
    int uBinarySteps;          // bisection steps where a crossing is bracketed
    int uShadowSteps;          // linear march: steps of the shadow march
    bool uFresnel;             // reflective: Schlick blend between the lit surface and the reflection
    bool uHasEnvMap;           // an equirectangular environment image instead of the procedural one
    float uNormalLod;          // the normals' mip level (0: as baked; k: each texel the mean of 2^k x 2^k)
    int uUnionLevel;           // multi-axis: the union grid's first level (99: no grid for this filter)
    int uUnionSize;            // its side at that level
    bool uCountFetches;        // IMPOSTOR_INSTRUMENT: add each fragment's texture reads to its pixel
    float uLodPixels;          // hierarchical march, view rays: stop the walk at blocks this many pixels wide
                               // (lodLevel; 0: always at voxels)
    int uFetchBudget;          // hierarchical march, view rays: after this many fetches accept the next block the
                               // pyramid does not rule out, at its entry (0: no budget)
    float uNearPlane;          // the camera's near plane distance (world): where the quad goes when the eye is close
    bool uOcclusion;           // uOccluder holds the occluder balls' depth: skip fragments behind it
    float uOccluderFar;        // uOccluder's scale: view-axis depth / uOccluderFar is stored (the far plane)
    int uOccluderFarFirst;     // the first instance (drawing order) the far variant's linear march draws
    bool uOccluderLinear;      // the other instances are drawn by the linear march too (--march linear)
};

// Per atlas: the volume, the frame grid, the bake axes and what the shader reads where.
IMPOSTOR_BLOCK(1) uniform ImpostorAtlas {
    mat3 uToUvw;               // world axes -> the primary axis's (u, v, w); its transpose maps back
    mat3 uAxisPerm[3];         // primary (u, v, w) -> axis k's (u, v, w); the identity for k = 0
    vec4 uAxisW[3];            // xyz: axis k's w direction in object space
    ivec4 uAxisLayers;         // layers of each bake axis (x, y, z: axes 0, 1, 2)
    ivec4 uAxisBase;           // each axis's first layer in uDepth (slice uAxisBase / 4), uNormal and uAlbedo
    vec3 uCenter;              // atlas volume centre, object space (0 when folded into the instances)
    float uRadius;             // bounding sphere radius, object space
    vec2 uAtlasSize;           // atlas width, height in texels
    float uHalfSize;           // cube half-size H, object space
    float uSphereRadius;       // bounding sphere radius in texture units, centred at 0.5
    float uTexel;              // one texel in texture units (1 / resolution)
    float uTileSize;           // texels per side of a frame's tile
    float uGutter;             // empty texels around each tile
    int uGridCols;             // tiles per atlas row
    int uLayers;               // the primary axis's layers (one-axis atlases)
    bool uHasNormal;
    bool uHasAlbedo;
    int uPyramidTop;           // the occupancy pyramid's top level: at most 16 blocks a side cover the tile
    bool uHasBounds;           // uBounds holds each frame's box (manifest frames.list[].bounds)
    bool uHasDop;              // uBounds' texels 3-7 hold each frame's 26-DOP's other slabs (impostor.vert's vDop;
                               // a port that leaves it false clips the view ray to the box alone)
};

// The far variant's linear march takes at least this many steps through the bounding sphere (farSteps in
// impostor.frag); occluder.vert shrinks the far instances' balls to it.
const int kFarMinSteps = 4;

// The textures, each at its unit.
IMPOSTOR_UNIT(0) uniform sampler2DArray uDepth;         // ceil(L / 4) slices, RGBA = 4 layers (sparse: each axis's
                                                        // first, RG = its layers 0-1 or the page's mark; firstSlice)
IMPOSTOR_UNIT(1) uniform sampler2DArray uNormal;        // L slices, RGB = object-space unit normal
IMPOSTOR_UNIT(2) uniform sampler2DArray uAlbedo;        // L slices, RGBA = linear albedo
IMPOSTOR_UNIT(3) uniform sampler2D uEnvMap;             // equirectangular environment
IMPOSTOR_UNIT(4) uniform sampler2DArray uDepthLinear;   // uDepth through a bilinear sampler (smooth filter)
IMPOSTOR_UNIT(5) uniform sampler2DArray uNormalLinear;  // uNormal through a bilinear sampler
IMPOSTOR_UNIT(6) uniform usampler2D uSmoothMask;        // bit s: the footprint here agrees on slice s's layers
IMPOSTOR_UNIT(7) uniform sampler2DArray uPyramid;       // RGBA16, slice frame * axes + k: (min, max, min, max) of w
IMPOSTOR_UNIT(8) uniform sampler3D uUnion;              // multi-axis: the pyramids' union, frames along w
IMPOSTOR_UNIT(10) uniform sampler2D uOccluder;          // the occlusion pre-pass: nearest ball's view-axis depth
                                                           // / uOccluderFar, per pixel
#ifndef IMPOSTOR_SPARSE
#define IMPOSTOR_SPARSE 0
#endif
#ifndef IMPOSTOR_SPARSE_MAPS
#define IMPOSTOR_SPARSE_MAPS 0
#endif
#ifndef IMPOSTOR_MAP_PAGE
#define IMPOSTOR_MAP_PAGE 9  // the map pages' side in texels: 12 for block maps (whole 4 x 4 blocks)
#endif
#if IMPOSTOR_SPARSE
// Sparse layers (libbake/sparse_depth.h; the preview defines IMPOSTOR_WHOLE1 and IMPOSTOR_WHOLE2, the first
// slices of axes 1 and 2 (99 where there is none), and the pool's side IMPOSTOR_POOL_SIDE, per atlas): each
// axis's first slice is whole, slice sliceCode(s) of uDepth; the others are sparse slices, -sliceCode(s) - 1,
// read through uPageTable's tiles. (A constant array indexed at run time made llvmpipe's frame 25 % slower;
// these are compares.)
int sliceCode(int s) {
    if (s == 0) return 0;
    if (s == IMPOSTOR_WHOLE1) return 1;
    if (s == IMPOSTOR_WHOLE2) return 2;
    return -(s - 1 - int(s > IMPOSTOR_WHOLE1) - int(s > IMPOSTOR_WHOLE2)) - 1;
}
IMPOSTOR_UNIT(11) uniform sampler2DArray uDepthPages;        // the pool: 9 x 9 pages, RGBA as uDepth (through a
                                                             // bilinear sampler; poolRead)
IMPOSTOR_UNIT(12) uniform highp usampler2DArray uPageTable;  // per 8 x 8 tile and slice (pair of layers with maps): R its depth page, G
                                                             // its map page (0 none; tileAt)
#if IMPOSTOR_SPARSE_MAPS
// The normals and albedo of every slice, paged (pool slice 4 L + c: layer c of the map pages in map pool
// slice L, a pool IMPOSTOR_MAP_POOL_SIDE a side; page 0 what the maps hold where a layer is absent); uNormal
// and uAlbedo are then not read (uNormal is, whole, with IMPOSTOR_NORMALS_WHOLE: --normal-lod above 0).
IMPOSTOR_UNIT(13) uniform sampler2DArray uNormalPages;
IMPOSTOR_UNIT(14) uniform sampler2DArray uAlbedoPages;
#endif
#endif
IMPOSTOR_UNIT(9) uniform sampler2D uBounds;             // RGBA32F, row = frame: texel 0 its box's min corner, 1 its
                                                           // max (object space, less uCenter): the proxy's extent;
                                                           // 2 its occluder ball (centre, radius; 0: none);
                                                           // 0's w: the radius inside the solid; with uHasDop,
                                                           // texels 3-7 the slabs of clipToDop (texture space)
