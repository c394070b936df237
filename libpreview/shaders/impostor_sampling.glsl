// Impostor shader: sampling the atlas (included by impostor.frag). Texture space is the
// atlas's unit cube: (u, v) picks a texel column of the current frame's tile, w a depth along the bake axis.

// Animation frames are tiles of one atlas: map the cube's (u, v) into this instance's frame and clamp to
// the tile's texel centres, so neither filtering nor the side-wall taps read a neighbouring frame.
vec2 atlasUv(vec2 uv) {
    vec2 origin = vec2(float(vFrame % uGridCols), float(vFrame / uGridCols)) * (uTileSize + 2.0 * uGutter) + uGutter;
    return (origin + clamp(uv * uTileSize, vec2(0.5), vec2(uTileSize - 0.5))) / uAtlasSize;
}

// The march's texture reads (depth slices, pyramid blocks): what --fetch-budget holds the view ray's march to
// (overBudget), so a port counts them too; the preview also reports them (IMPOSTOR_INSTRUMENT: `preview
// --steps`, verify's fetches_mean). With the counter behind IMPOSTOR_INSTRUMENT, as it was, the source a port
// compiles (0) did not compile (glslangValidator: gFetches undeclared, in 120 of 288 variants).
int gFetches = 0;
#define IMPOSTOR_FETCH() gFetches++

const bool uSmooth = IMPOSTOR_SMOOTH != 0;  // topology-aware bilinear depths and normals (see depthSlice)

// The 2 x 2 texels around uv for bilinear filtering: the lower-left one and the weights.
void footprint(vec2 uv, out ivec2 i0, out vec2 f) {
    vec2 x = atlasUv(uv) * uAtlasSize - 0.5;
    i0 = ivec2(floor(x));
    f = x - floor(x);
}

// Whether the four texels around uv agree on slice s's topology: the same layers present, each within
// 32 texels of depth across them (precomputed per footprint when the atlas is loaded).
bool smoothAt(vec2 uv, int s) {
    ivec2 i0;
    vec2 f;
    footprint(uv, i0, f);
    uint m = texelFetch(uSmoothMask, clamp(i0, ivec2(0), ivec2(uAtlasSize) - 1), 0).r;
    return s < 16 && (m & (1u << uint(s))) != 0u;
}

#if IMPOSTOR_SPARSE
// The tile table's entry at uv in its layer t (libbake::SparseDepth::tileTexels): R the depth's page of
// slice t (0 where the tile has none; an axis's first slice has one where a texel has more than its pair);
// with IMPOSTOR_SPARSE_MAPS, layer t is map slice t (layers 2 t and 2 t + 1: map pages hold two), G its map
// page, and R the depth page of slice t / 2 in even layers (libbake::SparseDepth::tableLayers); for the
// tile holding the texel below and left of uv (a bilinear footprint's first; the page holds that texel and
// the next column and row, so both the nearest texel and the footprint lie in it). `local`: uv's texel
// coordinate within the page.
uvec2 tileAt(vec2 uv, int t, out vec2 local) {
    vec2 x = atlasUv(uv) * uAtlasSize;
    ivec2 tile = ivec2(floor(x - 0.5)) >> 3;  // x - 0.5 >= 0 (atlasUv keeps to texel centres)
    local = x - vec2(tile * 8);  // exact: a multiple of 8 below x
    return texelFetch(uPageTable, ivec3(tile, t), 0).rg;
}
// A page's first texel in its pool and its pool slice, from an entry: column | row << 8 | pool slice << 16
// (libbake::pageEntry): shifts, where integer division made llvmpipe's frame 30 % slower.
// `side`: the pages' side in texels (9; a block map's 12, IMPOSTOR_MAP_PAGE).
ivec2 pageOrigin(uint e, int side) { return ivec2(int(e & 255u), int((e >> 8) & 255u)) * side; }

// A pool's texel, one read through the pool's bilinear sampler either way (llvmpipe runs both sides of a
// branch under a mask). Nearest: the texel a nearest read of the whole texture picks, at its centre, where
// the weights are 1 and 0 (the page's offset is kept an integer: added to the coordinate as a float it
// rounded 7.99999 up to the next texel; the side is a power of two, so the coordinate is exact). Bilinear:
// at the point itself, where the offset rounds a weight's last bits (a colour value 1 off in a few pixels).
vec4 poolRead(sampler2DArray pool, float side, ivec2 page, vec2 local, int layer, bool linear) {
#ifdef IMPOSTOR_SPARSE_BILINEAR
    linear = true;  // --filter bilinear: as the whole textures are filtered then
#endif
    vec2 at = linear ? vec2(page) + local : vec2(page + ivec2(floor(local))) + 0.5;
    return textureLod(pool, vec3(at / side, float(layer)), 0.0);
}

// Sparse slice s's depths at uv, or 1 (the sentinel) where the tile has no page: then the table's read is
// the only one (as a whole slice's); where it has one, one fetch more.
vec4 sparseSlice(vec2 uv, int s, bool linear) {
    IMPOSTOR_FETCH();  // the table's
    vec2 local;
#if IMPOSTOR_SPARSE_MAPS
    uint e = tileAt(uv, 2 * s, local).r;
#else
    uint e = tileAt(uv, s, local).r;
#endif
    if (e == 0u) return vec4(1.0);
    IMPOSTOR_FETCH();  // the page's
    return poolRead(uDepthPages, IMPOSTOR_POOL_SIDE, pageOrigin(e, 9), local, int(e >> 16), linear);
}
#endif

// Depths of slice s at uv. Nearest texel, or with uSmooth bilinear where the four texels around uv agree
// on the solid's topology: the staircase of nearest depths becomes the continuous surface it samples,
// while silhouettes and depth discontinuities stay sharp.
vec4 wholeRead(vec2 uv, int t, bool linear) {  // slice t of uDepth
    IMPOSTOR_FETCH();
#ifdef IMPOSTOR_DEPTH_IN_PYRAMID
    // One axis, nearest reads (libbake::firstSliceInPyramid): no uDepth; its one whole slice is read from level
    // 0 of the occupancy pyramid of the columns' own ranges, (layer 0, layer 1) and (layer 2, the last; 1 after
    // an odd count), (1, 0) where empty, the same 16 bits as the depth (libbake::occupancyPyramid). The texel a
    // nearest read of uDepth picks: the column under uv, clamped to the tile.
    ivec2 col = ivec2(floor(atlasUv(uv) * uAtlasSize)) - ivec2(vec2(float(vFrame % uGridCols), float(vFrame / uGridCols)) * (uTileSize + 2.0 * uGutter) + uGutter);
    vec4 r = texelFetch(uPyramid, ivec3(col, vFrame), 0);
    vec2 a = r.x <= r.y ? r.xy : vec2(1.0), b = r.z <= r.w ? r.zw : vec2(1.0);
#if IMPOSTOR_SPARSE && defined(IMPOSTOR_WHOLE_PAIRS)
    return r.z <= r.w ? vec4(1.0, 0.0, 1.0, 1.0) : vec4(a, 1.0, 1.0);  // the pair, (1, 0) where the texel has more
#else
    return vec4(a, b);  // at most four layers: the slice
#endif
#endif
    if (linear) return textureLod(uDepthLinear, vec3(atlasUv(uv), float(t)), 0.0);
    return textureLod(uDepth, vec3(atlasUv(uv), float(t)), 0.0);
}
#if IMPOSTOR_SPARSE && defined(IMPOSTOR_WHOLE_PAIRS) && !defined(IMPOSTOR_SPARSE_BILINEAR)
#define IMPOSTOR_PAIRS 1
#else
#define IMPOSTOR_PAIRS 0
#endif
#if IMPOSTOR_SPARSE
// Slice t of uDepth, stack slice s (an axis's first). Where the preview keeps only pairs whole
// (IMPOSTOR_WHOLE_PAIRS: libbake::SparseDepth::pairs), uDepth holds its layers 0-1 (RG) and
// (1, 0) where the texel has more than two boundaries (libbake::wholePairs: no texel holds that pair, as an
// absent layer 0 has every layer absent); there `more` is set, the slice reads as empty, and its four
// layers are read from the slice's page as the next slice of the column (IMPOSTOR_PAIRS: the loops over a
// column's slices take one iteration more, the page's, where some pixel is still in the loop: llvmpipe runs
// an if's reads for every pixel under a mask, a loop's next iteration only where a pixel needs it; a read
// behind a loop of its own here made the one-axis duck's frame 100 -> 130 ms). --filter bilinear would
// blend the mark with its neighbours, so that draw reads a copy with the four layers whole
// (IMPOSTOR_SPARSE_BILINEAR).
vec4 firstSlice(vec2 uv, int t, bool linear, out bool more) {
    vec4 d = wholeRead(uv, t, linear);
#if IMPOSTOR_PAIRS
    more = d.x > d.y;
    return more ? vec4(1.0) : vec4(d.xy, 1.0, 1.0);
#else
    more = false;
    return d;
#endif
}
#endif
vec4 depthSlice(vec2 uv, int s) {
    bool linear = uSmooth && smoothAt(uv, s);
#if IMPOSTOR_SPARSE
    int code = sliceCode(s);
    if (code < 0) return sparseSlice(uv, s, linear);
    bool more;
    vec4 d = firstSlice(uv, code, linear, more);
#if IMPOSTOR_PAIRS
    if (more) d = sparseSlice(uv, s, linear);
#endif
    return d;
#else
    return wholeRead(uv, s, linear);
#endif
}

// Axis k's first slice (whole: read without the sparse test) and a later slice s of the stack (sparse where
// the preview stores them so). The loops over a column's slices read the first before the loop and the
// later ones at the top of the loop behind `if (s > 0)`, which the compiler peels off the first iteration
// (NIR's loop peeling): llvmpipe runs both sides of a branch under a mask, and with one depthSlice for every
// slice the sparse path's reads ran for the whole slices too (the duck's frame 1049 -> 1331 ms). With
// IMPOSTOR_PAIRS a loop's iteration s reads the column's slice s - 1 (columnSlice), so iteration 1 reads the
// first slice's page where `more`; a slice's layers are 4 sliceOf(s) + c; the loop ends after iteration s
// where columnEnds.
vec4 wholeSlice(vec2 uv, int k, out bool more) {
    int s = uAxisBase[k] / 4;
    bool linear = uSmooth && smoothAt(uv, s);
#if IMPOSTOR_SPARSE
    return firstSlice(uv, k, linear, more);
#else
    more = false;
    return wholeRead(uv, s, linear);
#endif
}
int sliceOf(int s) { return max(s - IMPOSTOR_PAIRS, 0); }
bool columnEnds(vec4 d, int s, bool more) { return d.w >= 1.0 && (s > 0 || !more); }
vec4 laterSlice(vec2 uv, int s) {
#if IMPOSTOR_SPARSE
    bool linear = uSmooth && smoothAt(uv, s);
    return sparseSlice(uv, s, linear);
#else
    return depthSlice(uv, s);
#endif
}
// Iteration s's slice of a column whose first slice is stack slice `first` (s > 0).
vec4 columnSlice(vec2 uv, int first, int s) { return laterSlice(uv, first + s - IMPOSTOR_PAIRS); }

// How uNormal holds a normal: 0, n * 0.5 + 0.5 in RGB (RGB10_A2 unorm); 1, the octahedral map
// (e + 1) / 2 in RG, z negated on even (entry) layers (BC5, --textures bc: libbake/block_compression.h);
// 2, the same in R and A (ASTC coded as R, R, R, G: --textures astc). The preview defines it per atlas.
#ifndef IMPOSTOR_NORMAL_OCT
#define IMPOSTOR_NORMAL_OCT 0
#endif
vec3 decodeNormal(vec4 t, int layer) {
#if IMPOSTOR_NORMAL_OCT
#if IMPOSTOR_NORMAL_OCT == 2
    vec2 e = t.xw * 2.0 - 1.0;
#else
    vec2 e = t.xy * 2.0 - 1.0;
#endif
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * mix(vec2(-1.0), vec2(1.0), greaterThanEqual(n.xy, vec2(0.0)));
    if ((layer & 1) == 0) n.z = -n.z;
    return n;
#else
    return t.xyz * 2.0 - 1.0;
#endif
}

#if IMPOSTOR_SPARSE_MAPS
// Layer `layer`'s map texel at uv in a map pool (IMPOSTOR_SPARSE_MAPS: every slice's maps are paged, the
// first ones too, so this is the one read whatever the layer: a choice between a whole texture and a page
// ran both reads under llvmpipe's masks, the duck's frame 1047 -> 977 ms without it). Page 0 holds what the
// map holds where the layer is absent. A block map's pages are 12 texels a side (whole blocks), a PNG map's 9.
vec4 mapRead(sampler2DArray pool, vec2 uv, int layer, bool linear) {
    vec2 local;
    uint e = tileAt(uv, layer >> 1, local).g;
    return poolRead(pool, IMPOSTOR_MAP_POOL_SIDE, pageOrigin(e, IMPOSTOR_MAP_PAGE), local, 2 * int(e >> 16) + (layer & 1), linear);
}
#endif

// Layer `layer`'s normal at uv (object space, not normalised), filtered as depthSlice filters depths,
// decoded from the texture's encoding.
vec3 normalAt(vec2 uv, int layer) {
    bool linear = uSmooth && smoothAt(uv, layer / 4);
#if IMPOSTOR_SPARSE_MAPS && !defined(IMPOSTOR_NORMALS_WHOLE)
    return decodeNormal(mapRead(uNormalPages, uv, layer, linear), layer);
#else
    if (linear) return decodeNormal(textureLod(uNormalLinear, vec3(atlasUv(uv), float(layer)), uNormalLod), layer);
    return decodeNormal(textureLod(uNormal, vec3(atlasUv(uv), float(layer)), uNormalLod), layer);
#endif
}

// Layer `layer`'s albedo at uv (sRGB decoded by the texture: linear RGB, A), through the albedo texture's
// filter (nearest, or bilinear with --filter bilinear).
vec4 albedoAt(vec2 uv, int layer) {
#if IMPOSTOR_SPARSE_MAPS
    return mapRead(uAlbedoPages, uv, layer, false);
#else
    return textureLod(uAlbedo, vec3(atlasUv(uv), float(layer)), 0.0);
#endif
}

// Multi-axis atlases (a Layered Depth Cube): the layers of every bake axis share the texture arrays, axis
// k's from layer uAxisBase[k] (a multiple of 4) on. The march runs in the primary axis's texture space;
// axis k sees the point p at uAxisPerm[k] * p (a permutation: the cube maps onto itself).
const int uAxes = IMPOSTOR_AXES;

vec3 axisPoint(int k, vec3 p) { return k == 0 ? p : uAxisPerm[k] * p; }

// Axis k's column under q (q in axis k's texture space): the layers below q.z, the distance along the
// axis from q to the nearest layer (2: the column holds none) and that layer (-1: none).
void columnAt(int k, vec3 q, out int below, out float dist, out int nearest) {
    below = 0;
    dist = 2.0;
    nearest = -1;
    int layers = uAxisLayers[k];
    bool more;
    vec4 d = wholeSlice(q.xy, k, more);
    for (int s = 0; s < (layers + 3) / 4 + IMPOSTOR_PAIRS; ++s) {
        if (s > 0) d = columnSlice(q.xy, uAxisBase[k] / 4, s);
        for (int c = 0; c < 4; ++c) {
            int l = 4 * sliceOf(s) + c;
            if (l < layers && d[c] < 1.0) {
                below += int(d[c] < q.z);
                float e = abs(d[c] - q.z);
                if (e < dist) {
                    dist = e;
                    nearest = l;
                }
            }
        }
        if (columnEnds(d, s, more)) break;  // layers increase and unused ones hold 1: the rest of the column is empty
    }
}

// The nearest-boundary rule: of the bake axes, the one whose column has a layer nearest to p (along that
// axis) decides whether p is inside. Near a surface that is the axis most nearly perpendicular to it (it
// samples the surface itself; an axis parallel to it sees only the neighbouring columns' far layers).
void insideAxis(int k, vec3 p, inout bool ins, inout int axis, inout int layer, inout float dist) {
    int below, nearest;
    float e;
    columnAt(k, axisPoint(k, p), below, e, nearest);
    if (e < dist) {
        dist = e;
        axis = k;
        layer = nearest;
        ins = (below & 1) == 1;
    }
}
bool insideAxes(vec3 p, out int axis, out int layer, out float dist) {
    bool ins = false;
    dist = 3.0;
    axis = 0;
    layer = -1;
    // Unrolled by hand: constant axis indices.
    insideAxis(0, p, ins, axis, layer, dist);
    if (uAxes > 1) insideAxis(1, p, ins, axis, layer, dist);
    if (uAxes > 2) insideAxis(2, p, ins, axis, layer, dist);
    return ins;
}

int layersBelow(vec2 uv, float w) {
    int n = 0;
    int slices = (uLayers + 3) / 4;
    bool more;
    vec4 d = wholeSlice(uv, 0, more);
    for (int s = 0; s < slices + IMPOSTOR_PAIRS; ++s) {
        if (s > 0) d = columnSlice(uv, 0, s);
        n += int(d.x < w) + int(d.y < w) + int(d.z < w) + int(d.w < w);
        if (columnEnds(d, s, more)) break;  // layers increase and unused ones hold 1: the rest of the column is empty
    }
    return n;
}

bool inside(vec3 p) {
#if IMPOSTOR_AXES > 1
    int axis, layer;
    float dist;
    return insideAxes(p, axis, layer, dist);
#else
    return (layersBelow(p.xy, p.z) & 1) == 1;
#endif
}

float layerDepth(vec2 uv, int layer) {
    vec4 d = depthSlice(uv, layer / 4);
    int c = layer % 4;
    return c == 0 ? d.x : (c == 1 ? d.y : (c == 2 ? d.z : d.w));
}

// The object-space normal of the boundary at p (zero where the atlas stores none) and the layer it lies
// on: of the layers just below and just above w, the nearer one. `sideWall`: p was reached through the
// side of a column, not through a layer.
vec3 boundaryNormal(vec3 p, bool sideWall, out int layer) {
    int below = layersBelow(p.xy, p.z);
    layer = below - 1;
    if (below < uLayers && (below == 0 || abs(layerDepth(p.xy, below) - p.z) < abs(layerDepth(p.xy, below - 1) - p.z)))
        layer = below;
    layer = clamp(layer, 0, uLayers - 1);
    vec3 n = vec3(0.0);
    if (uHasNormal) n = normalAt(p.xy, layer);
    if (sideWall && uHasNormal && (below & 1) == 1 && below < uLayers) {
        // Entered through the side of a column, inside the interval between layers below-1 and below. The
        // wall there runs from that interval's entry surface to its exit surface: interpolate their normals
        // by where p lies between them (a curved wall turns from one to the other). When both face along
        // w (a slab's top and bottom beside its flat side: no lateral part to interpolate), the normal
        // points from inside to outside across the texels around p instead (the inside test's gradient
        // on a ring of neighbours).
        vec3 e = normalAt(p.xy, below - 1);
        vec3 x = normalAt(p.xy, below);
        float d0 = layerDepth(p.xy, below - 1), d1 = layerDepth(p.xy, below);
        vec3 blend = mix(e, x, clamp((p.z - d0) / max(d1 - d0, 1e-6), 0.0, 1.0));
        bool slab = abs((uToUvw * e).z) > 0.9 && abs((uToUvw * x).z) > 0.9;
        if (!slab && dot(blend, blend) > 0.25) {
            n = blend;
        } else {
            // Sixteen taps on a ring of two texels: the solid side's directions summed, pointing away.
            vec2 g = vec2(0.0);
            for (int k = 0; k < 16; ++k) {
                vec2 dir = vec2(cos(0.3926991 * float(k)), sin(0.3926991 * float(k)));
                if (inside(p + vec3(dir * (2.0 * uTexel), 0.0))) g -= dir;
            }
            if (dot(g, g) > 0.0) n = transpose(uToUvw) * normalize(vec3(g, 0.0));
        }
    }
    return n;
}

// The environment for everything that leaves the volume: the image when one is bound (equirectangular,
// the mapping libtrace::EnvironmentMap::sample uses), else the procedural one. Both from shading.glsl.
vec3 envColor(vec3 d) {
    if (!uHasEnvMap) return proceduralEnvironment(d);
    return textureLod(uEnvMap, equirectUv(d), 0.0).rgb;
}
