// Impostor shader, the hierarchical march's walk (included by impostor.frag after the sampling part;
// compiled in where IMPOSTOR_MARCH is 1). The atlas's voxels (uTileSize per side: a texel column cut into
// cubes of one texel) are grouped into blocks of 2^k voxels a side, k = 0 (a voxel) up to uPyramidTop (the
// whole tile). For each bake axis, its occupancy pyramid (libbake::occupancyPyramid) holds per block of
// columns two w-ranges that contain all its solid: a block is empty when, for every axis, the ray's span
// along that axis's w inside the block misses both ranges. The walk starts at the top; an empty block is
// skipped whole (and the walk climbs a level where it leaves its parent), a block that may hold solid is
// entered a level down, and each voxel that may hold solid is handed to the caller as a segment for the
// exact column test. Blocks are cubes aligned in every axis, so each axis sees one block of its own
// pyramid: one texel read per axis and block. Nothing the ray passes through is left untested: a part
// thinner than a voxel is found in the voxel it lies in.


// The level the walk hands segments over at (0: voxels). main() raises it to lodLevel() for the view ray only
// (shadow, mirror and refraction rays walk down to voxels).
int gStopLevel = 0;
// Whether the view ray's march is held to uFetchBudget (main() sets it around viewHit, as gStopLevel),
// whether the budget cut it short, and whether it is past twice the budget (see nextCandidate).
bool gBudgeted = false, gBudgetCut = false, gBudgetHit = false;
bool overBudget() {
    if (!gBudgeted || uFetchBudget <= 0 || gFetches < uFetchBudget) return false;
    gBudgetCut = true;
    return true;
}

// Level of detail by screen footprint: the coarsest pyramid level whose blocks are at most uLodPixels pixels
// wide where this fragment's ray enters (texels per pixel from the quad's derivatives; 0 when a voxel is
// wider than that, or uLodPixels is 0). The walk then hands blocks of that level to the segment test instead
// of descending to voxels: where a block is under a pixel, the voxels inside it are beyond what the pixel
// can resolve. Call in uniform control flow (derivatives).
int lodLevel() {
    if (uLodPixels <= 0.0) return 0;
    float texelsPerPixel = uTileSize * max(length(dFdx(vOrigin)), length(dFdy(vOrigin)));
    return clamp(int(floor(log2(max(texelsPerPixel * uLodPixels, 1.0)))), 0, uPyramidTop);
}

// Whether axis k's block (level, c: the block's index in the primary axis's grid) may hold solid where the
// segment a-b (inside the block) passes: a-b's span along axis k's w meets one of its ranges. wa and wb hold
// the segment's ends' w along each axis (component k: axis k's), computed once per block for all axes from
// the ray's (the permutation's row times o + d t, which is that component of o + d t: the same bits).
bool blockMeets(int k, int level, ivec3 c, vec3 wa, vec3 wb) {
    ivec3 ck = k == 0 ? c : ivec3(uAxisPerm[k] * vec3(c) + 0.5);  // a permutation of the block's index
    vec4 r = texelFetch(uPyramid, ivec3(ck.xy, vFrame * uAxes + k), level);
    IMPOSTOR_FETCH();
    float za = wa[k], zb = wb[k];
    float lo = min(za, zb), hi = max(za, zb);
    return (r.x <= hi && lo <= r.y) || (r.z <= hi && lo <= r.w);
}

// Multi-axis atlases: from level uUnionLevel up, whether any axis marks the block, one read (a 3D grid per
// frame, stacked along w; libbake::unionGrid). On level uUnionLevel an unmarked block's texel also holds
// `gap`, its chessboard distance in blocks to the nearest marked block of the frame (1 to 127, /255;
// libbake::chessboardDistance): every block within gap - 1 of it is empty too. 0 elsewhere.
bool blockMayHit(int level, ivec3 c, vec3 a, vec3 b, out int gap) {  // a, b: per axis w (blockMeets)
    gap = 0;
    if (uAxes > 1 && level >= uUnionLevel) {
        int k = level - uUnionLevel;
        IMPOSTOR_FETCH();
        float v = texelFetch(uUnion, ivec3(c.xy, c.z + vFrame * (uUnionSize >> k)), k).r;
        if (k == 0 && v <= 0.5) gap = int(v * 255.0 + 0.5);
        return v > 0.5;
    }
    if (blockMeets(0, level, c, a, b)) return true;
    if (uAxes > 1 && blockMeets(1, level, c, a, b)) return true;
    return uAxes > 2 && blockMeets(2, level, c, a, b);
}

// Where a walk starts: the top, one block for the tile; on a multi-axis atlas, the union grid's level (its
// distances take the walk through empty space: see nextCandidate).
int walkStart() { return uAxes > 1 && uUnionLevel <= uPyramidTop ? uUnionLevel : uPyramidTop; }

// The next segment of o + t d, from t on and before t1, that may meet the solid: [ta, tb], a voxel the
// pyramid does not rule out (or, for a march that is inside the solid, `ins`, also an empty block: the ray
// has left the solid by then). Advances t past it; `level` carries the walk between calls (start it at
// walkStart()), `tSafe` the end of the last block skipped. False when the ray reaches t1 first.
bool nextCandidate(vec3 o, vec3 d, bool ins, float t1, inout float t, inout int level, inout float tSafe,
                   out float ta, out float tb) {
    bvec3 still = lessThan(abs(d), vec3(1e-12));  // no motion along that axis: never leaves its block there
    vec3 inv = 1.0 / mix(d, vec3(1.0), vec3(still));
    vec3 ahead = mix(step(0.0, d), vec3(0.0), vec3(still));                  // the face the ray leaves through
    vec3 nudge = mix(sign(d) * 1e-3, vec3(0.0), vec3(still));  // on a face: the block ahead (in voxels)
    float dmax = max(abs(d.x), max(abs(d.y), abs(d.z)));
    int last = int(uTileSize) - 1;
    // The ray's w along each axis (blockMeets): axis k's is the component of o + d t its permutation picks.
    vec3 wo = vec3(o.z, uAxes > 1 ? axisPoint(1, o).z : 0.0, uAxes > 2 ? axisPoint(2, o).z : 0.0);
    vec3 wd = vec3(d.z, uAxes > 1 ? axisPoint(1, d).z : 0.0, uAxes > 2 ? axisPoint(2, d).z : 0.0);
    ta = t;
    tb = t;
    for (int it = 0; it < 65536 && t < t1; ++it) {
        float s = float(1 << level) * uTexel;  // the block's side in texture units
        vec3 p = o + d * t;
        float scale = 1.0 / float(1 << level);  // blocks per voxel
        ivec3 c = clamp(ivec3(floor((p * uTileSize + nudge) * scale)), ivec3(0), ivec3(last >> level));
        vec3 tx = mix(((vec3(c) + ahead) * s - o) * inv, vec3(1e30), vec3(still));
        float tExit = min(min(tx.x, tx.y), min(tx.z, t1));
        tExit = max(tExit, t + 1e-4 * s / dmax);  // always forward, even where rounding says otherwise
        int gap;
        bool may = blockMayHit(level, c, wo + wd * t, wo + wd * min(tExit, t1), gap);
        if (!ins && overBudget()) {
            // The fetch budget is spent: the walk descends no further, and blocks of this level that may hold
            // solid go to the caller, which tests each as one segment; empty ones are passed. From twice the
            // budget on, the next block that may hold solid is the hit (gBudgetHit: the caller takes its
            // entry, never beyond the surface), and an empty one ends the ray: a miss.
            gBudgetHit = gFetches >= 2 * uFetchBudget;
            if (gBudgetHit && !may) return false;
            if (may) {
                ta = t;
                tb = min(tExit, t1);
                t = tExit;
                return true;
            }
        }
        if (!may) {
            if (ins) {
                ta = t;
                tb = tExit;
                t = tExit;
                return true;
            }
            if (gap >= 1) {
                // On the union grid's level the distances replace the climb: an empty-space leap out of the
                // cube of blocks within gap - 1 of this one, all empty (its faces are block faces of this
                // level, so the walk goes on from where it would have arrived block by block), or the next
                // block where a marked one is adjacent.
                vec3 faces = vec3(c) + mix(vec3(float(1 - gap)), vec3(float(gap)), ahead);
                vec3 tl = mix((faces * s - o) * inv, vec3(1e30), vec3(still));
                t = gap >= 2 ? max(tExit, min(min(tl.x, tl.y), min(tl.z, t1))) : tExit;
                tSafe = t;
                continue;
            }
            t = tExit;
            tSafe = t;
            // Climb where the walk leaves the parent block (its parent may be empty too).
            if (level < uPyramidTop && ivec3(floor(((o + d * t) * uTileSize + nudge) * (0.5 * scale))) != (c >> 1)) ++level;
            continue;
        }
        if (level > gStopLevel) {
            --level;
            continue;
        }
        if (level < gStopLevel) {
            // A walk that started on the union grid's level, below the view ray's stop level (level of
            // detail): from here, the stop level's block around this one is the segment, and the walk goes on
            // at that level.
            level = gStopLevel;
            s = float(1 << level) * uTexel;
            c = clamp(ivec3(floor((p * uTileSize + nudge) / float(1 << level))), ivec3(0), ivec3(last >> level));
            tx = mix(((vec3(c) + ahead) * s - o) * inv, vec3(1e30), vec3(still));
            tExit = max(min(min(tx.x, tx.y), min(tx.z, t1)), t + 1e-4 * s / dmax);
        }
        ta = t;
        tb = min(tExit, t1);
        t = tExit;
        return true;
    }
    return false;
}
