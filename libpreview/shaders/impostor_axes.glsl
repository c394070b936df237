// Impostor shader, multi-axis atlases (included by impostor.frag after the traversal; compiled in only
// where IMPOSTOR_AXES > 1). The same segments as the one-axis march, each tested against every bake
// axis's column under its end: a layer that the segment crosses there (in the direction asked for, and
// confirmed in the column at the crossing) is an exact hit; else where the nearest-boundary rule says
// the end is on the other side, the segment is bisected and the crossing solved on the deciding axis's
// layer. Shading blends the axes whose nearest layer lies within a texel of the nearest one, each
// weighted by how squarely it sees the surface (|n . w_k|^2), so a wall takes its normal and colour from
// the axis that faces it; the far variant (IMPOSTOR_FAR) shades with the layer its hit lies on alone
// (farSurface).

// The layers of one depth slice (4 channels) of a column that face the way asked for: even layers (the
// entries along +w) for `even`, else odd ones. Unused layers hold the sentinel 1.0 and count nowhere.
vec4 parityMask(bool even) { return even ? vec4(1.0, 0.0, 1.0, 0.0) : vec4(0.0, 1.0, 0.0, 1.0); }
float minOf(vec4 v) { return min(min(v.x, v.y), min(v.z, v.w)); }

// A crossing at fraction g of qa-qb (axis k's texture space) of a layer of parity `even`, read in the
// column under qb, confirmed in the column at the crossing itself (the ray may cross that depth over
// another column): the fraction solved in that column, or 2 when no such layer lies within a texel there.
int gCrossLayer = -1;  // confirmCrossing's layer (of axis k's stack) where it returns a fraction
float confirmCrossing(int k, vec3 qa, vec3 qb, float g, bool even) {
    vec3 qc = mix(qa, qb, g);
    float dz = qb.z - qa.z;
    float best = 2.0, bestErr = uTexel;
    bool more;
    vec4 d = wholeSlice(qc.xy, k, more);
    for (int s = 0; s < (uAxisLayers[k] + 3) / 4 + IMPOSTOR_PAIRS; ++s) {
        if (s > 0) d = columnSlice(qc.xy, uAxisBase[k] / 4, s);
        vec4 err = mix(vec4(2.0), abs(d - qc.z), vec4(lessThan(d, vec4(1.0))) * parityMask(even));
        float e = minOf(err);
        if (e <= bestErr) {
            bestErr = e;
            vec4 pick = vec4(equal(err, vec4(e)));
            best = clamp((dot(d, pick) / dot(pick, pick) - qa.z) / dz, 0.0, 1.0);
            gCrossLayer = 4 * sliceOf(s) + (pick.x > 0.0 ? 0 : pick.y > 0.0 ? 1 : pick.z > 0.0 ? 2 : 3);
        }
        if (columnEnds(d, s, more)) break;
    }
    return best;
}

// Axis k's part of stepAxes: its column under the segment's midpoint read once; `fk`: the fraction of a-b
// where the ray crosses that column's first layer towards the other side (2: none); the nearest-boundary
// rule's inputs at the fractions `at` of a-b (the column's nearest layer along the axis and whether the
// point is inside it), merged into distB and insB where this axis is the nearest so far. (Called with
// constant k, so that the compiler unrolls the axes and every uniform index is constant.)
void stepAxis(int k, vec3 a, vec3 b, bool ins, vec2 at, out float fk, inout vec2 distB, inout bvec2 insB) {
    vec3 qa = axisPoint(k, a), qb = axisPoint(k, b), qm = 0.5 * (qa + qb);
    float dz = qb.z - qa.z;
    bool moves = abs(dz) > 1e-7;
    bool even = (dz > 0.0) != ins;  // the layers that lead to the other side
    vec2 qz = qa.z + dz * at;
    vec2 below = vec2(0.0), e = vec2(2.0);
    fk = 2.0;
    bool more;
    vec4 d = wholeSlice(qm.xy, k, more);
    for (int s = 0; s < (uAxisLayers[k] + 3) / 4 + IMPOSTOR_PAIRS; ++s) {
        if (s > 0) d = columnSlice(qm.xy, uAxisBase[k] / 4, s);
        vec4 valid = vec4(lessThan(d, vec4(1.0)));
        below += vec2(dot(valid, vec4(lessThan(d, vec4(qz.x)))), dot(valid, vec4(lessThan(d, vec4(qz.y)))));
        e = min(e, vec2(minOf(mix(vec4(2.0), abs(d - qz.x), valid)), minOf(mix(vec4(2.0), abs(d - qz.y), valid))));
        if (moves) {
            vec4 g = (d - qa.z) / dz;
            vec4 ok = valid * parityMask(even) * vec4(greaterThanEqual(g, vec4(0.0))) * vec4(lessThanEqual(g, vec4(1.0)));
            fk = min(fk, minOf(mix(vec4(2.0), g, ok)));
        }
        if (columnEnds(d, s, more)) break;  // layers increase and unused ones hold 1: the rest of the column is empty
    }
    bvec2 nearer = lessThan(e, distB);
    distB = mix(distB, e, vec2(nearer));
    bvec2 odd = equal(ivec2(below) & ivec2(1), ivec2(1));
    insB = bvec2(mix(vec2(insB), vec2(odd), vec2(nearer)));
}

// The fractions of a segment where stepAxes applies the nearest-boundary rule: a linear march's long
// segment at its midpoint only (the columns read are the midpoint's); a hierarchical march's voxel, whose
// columns are the same all along it, at its midpoint and its end (the rule's state can change inside a
// voxel where the axes' nearest layers trade places; the end costs no texture reads, and a voxel that
// holds the state at its end hands a known point to the next).
const vec2 kSegmentMidpoint = vec2(0.5);
const vec2 kVoxelPoints = vec2(0.5, 1.0);

// One segment a-b (primary texture space) of a march that is `ins` at a, one column read per axis: true
// when it may meet a boundary. `f[k]`: where along a-b axis k's column has a layer towards the other side
// (2: none; not yet confirmed, see confirmAxes); `flipAt`: the first of the fractions `at` where the
// nearest-boundary rule puts the ray on the other side (2: none).
bool stepAxes(vec3 a, vec3 b, bool ins, vec2 at, out vec3 f, out float flipAt) {
    vec2 distB = vec2(3.0);
    bvec2 insB = bvec2(false);
    f = vec3(2.0);
    stepAxis(0, a, b, ins, at, f.x, distB, insB);
    stepAxis(1, a, b, ins, at, f.y, distB, insB);
    if (uAxes > 2) stepAxis(2, a, b, ins, at, f.z, distB, insB);
    bvec2 other = notEqual(insB, bvec2(ins));
    flipAt = other.x ? at.x : (other.y ? at.y : 2.0);
    return flipAt <= 1.0 || min(f.x, min(f.y, f.z)) <= 1.0;
}

// The candidates f of stepAxes confirmed in the columns at their crossings: the first confirmed fraction
// of a-b, or 2 when none holds.
// The last hit of marchAxes: the axis whose layer it lies on (the confirming or the deciding one), that
// layer (of the axis's stack; -1: none) and the column (axis k's uv) where it was read.
int gHitAxis = 0;
int gHitLayer = -1;
vec2 gHitUv = vec2(0.0);
float confirmAxes(vec3 a, vec3 b, bool ins, vec3 f) {
    float best = 2.0;
    for (int k = 0; k < uAxes; ++k) {
        if (f[k] > 1.0 || f[k] >= best) continue;
        vec3 qa = axisPoint(k, a), qb = axisPoint(k, b);
        float g = confirmCrossing(k, qa, qb, f[k], (qb.z > qa.z) != ins);
        if (g < best) {
            best = g;
            gHitAxis = k;
            gHitLayer = gCrossLayer;
            gHitUv = mix(qa, qb, f[k]).xy;
        }
    }
    return best;
}

// Axis k's own inside test at p (primary texture space).
bool insideAxis(int k, vec3 p) {
    int below, nearest;
    float dist;
    columnAt(k, axisPoint(k, p), below, dist, nearest);
    return (below & 1) == 1;
}

// How squarely axis k sees its layer `layer` at q (its texture space): |n . w_k| of the stored normal, 1
// where none is stored.
float facingAxis(int k, vec3 q, int layer) {
    if (!uHasNormal || layer < 0) return 1.0;
    vec3 n = normalAt(q.xy, uAxisBase[k] + layer);
    return dot(n, n) > 0.25 ? abs(dot(normalize(n), uAxisW[k].xyz)) : 1.0;
}

void decideAxis(int k, vec3 p, inout bool ins, inout int axis, inout float best) {
    int below, nearest;
    float dist;
    vec3 q = axisPoint(k, p);
    columnAt(k, q, below, dist, nearest);
    if (nearest < 0) return;
    // An axis that sees its nearest layer at less than half density (|n . w| < 0.5) knows where that
    // surface is only to within its columns' staircase: it decides only where no axis sees better.
    float rank = dist + (facingAxis(k, q, nearest) < 0.5 ? 4.0 : 0.0);
    if (rank < best) {
        best = rank;
        axis = k;
        ins = (below & 1) == 1;
    }
}

// The decision at a point where the march's cheap test (the nearest layer of any axis) saw the state
// change: the nearest layer among the axes that see theirs at half density or better (any axis where
// none does); its axis, and whether p is inside. Read once per candidate boundary, not per step.
bool decideAxes(vec3 p, out int axis) {
    bool ins = false;
    float best = 100.0;
    axis = 0;
    decideAxis(0, p, ins, axis, best);
    decideAxis(1, p, ins, axis, best);
    if (uAxes > 2) decideAxis(2, p, ins, axis, best);
    return ins;
}

// Where the state `ins` changes between ta and tb along o + t d (tb on the other side, decided by
// `axis`): bisected `steps` times on that axis's own inside test (one column read a step), then solved
// on its nearest layer.
float solveAxes(vec3 o, vec3 d, bool ins, float ta, float tb, int steps, int axis) {
    for (int k = 0; k < steps; ++k) {
        float tm = 0.5 * (ta + tb);
        if (insideAxis(axis, o + d * tm) != ins) tb = tm;
        else ta = tm;
    }
    vec3 pa = o + d * ta, pb = o + d * tb;
    int below, nearest;
    float dist;
    vec3 qa = axisPoint(axis, pa), qb = axisPoint(axis, pb);
    columnAt(axis, ins ? qa : qb, below, dist, nearest);
    gHitLayer = nearest;
    gHitUv = (ins ? qa : qb).xy;
    if (nearest < 0) return tb;
    float depth = layerDepth((ins ? qa : qb).xy, uAxisBase[axis] + nearest);
    float dz = qb.z - qa.z;
    float g = abs(dz) > 1e-9 ? (depth - qa.z) / dz : 2.0;
    return g >= 0.0 && g <= 1.0 ? mix(ta, tb, g) : tb;
}

// The first boundary along o + t d over [t0, t1] (`steps` segments) where the state `ins` changes: its t
// (negative t is in front of the view quad); false when there is none. The scan reads one column per axis
// and segment; candidates are confirmed, and crossings solved, after the scan stops (SIMD lanes that
// stop at different segments then share that work), resuming where a candidate did not hold.
bool marchAxes(vec3 o, vec3 d, float t0, float t1, int steps, bool ins, int binarySteps, out float t) {
    t = t1;
#if IMPOSTOR_MARCH == 1
    // Hierarchical: the voxels the pyramid walk hands over are the segments, each in one column of every
    // axis (`steps` is not used); tSafe moves past every block the walk skipped.
    if (!clipToCube(o, d, t0, t1)) return false;
    float tc = t0, tSafe = t0, ta, tb;
    int level = walkStart();
    while (nextCandidate(o, d, ins, t1, tc, level, tSafe, ta, tb)) {
        // Past the fetch budget the walk hands over blocks of the level it had reached (nextCandidate): each is
        // tested as a linear march's segment, by the columns under its midpoint; past twice the budget the
        // block is the hit, at its entry.
        if (!ins && gBudgetHit) {
            t = ta;
            return true;
        }
        vec2 at = !ins && overBudget() ? kSegmentMidpoint : kVoxelPoints;
        vec3 f;
        float flipAt;
        if (!stepAxes(o + d * ta, o + d * tb, ins, at, f, flipAt)) {
            tSafe = tb;  // the rule holds `ins` at the voxel's end
            continue;
        }
        float g = confirmAxes(o + d * ta, o + d * tb, ins, f);
        if (g <= 1.0) {
            t = mix(ta, tb, g);
            return true;
        }
        int axis;
        float tm = mix(ta, tb, min(flipAt, 1.0));
        if (flipAt <= 1.0 && decideAxes(o + d * tm, axis) != ins) {
            gHitAxis = axis;
            t = solveAxes(o, d, ins, flipAt > 0.75 ? mix(ta, tb, 0.5) : tSafe, tm, binarySteps, axis);
            return true;
        }
        tSafe = tm;
    }
    return false;
#else
    float len = (t1 - t0) / float(steps);
    ivec2 span = spanSteps(t0, t1, steps);  // the steps outside the view ray's 26-DOP hold nothing
    int i = span.x;
    float tSafe = t0 + len * float(i);  // the last point known to be on the `ins` side (a segment's midpoint)
    float ta = tSafe, tb = tSafe;
    for (int round = 0; round < 6 && i < span.y; ++round) {
        vec3 f = vec3(2.0);
        float flipAt = 2.0;
        bool found = false;
        for (; i < span.y && !found; ++i) {
            if (tb > t0) tSafe = 0.5 * (ta + tb);  // the previous segment's midpoint
            ta = t0 + len * float(i);
            tb = ta + len;
            found = stepAxes(o + d * ta, o + d * tb, ins, kSegmentMidpoint, f, flipAt);
        }
        bool flips = flipAt <= 1.0;
        if (!found) return false;
        float g = confirmAxes(o + d * ta, o + d * tb, ins, f);
        if (g <= 1.0) {
            t = mix(ta, tb, g);
            return true;
        }
        int axis;
        float tm = 0.5 * (ta + tb);
        if (flips && decideAxes(o + d * tm, axis) != ins) {
            gHitAxis = axis;
            t = solveAxes(o, d, ins, tSafe, tm, binarySteps, axis);
            return true;
        }
        tSafe = tm;
    }
    return false;
#endif
}

// Axis k's contribution to surfaceAxes: its nearest layer at p, if within a texel of the nearest of all
// (dmin), weighted by nearness and by how squarely the axis sees it.
void surfaceAxis(int k, vec3 p, vec3 view, float dist, int layer, float dmin, inout vec3 n, inout vec4 albedo,
                 inout float wsum) {
    if (layer < 0 || dist > dmin + uTexel) return;
    vec3 q = axisPoint(k, p);
    int l = uAxisBase[k] + layer;
    vec3 nk = uHasNormal ? normalAt(q.xy, l) : vec3(0.0);
    bool stored = dot(nk, nk) > 0.25;
    float facing = stored ? abs(dot(normalize(nk), uAxisW[k].xyz)) : 1.0;
    float w = (1.0 - (dist - dmin) / uTexel) * (facing * facing + 0.01);
    if (stored) n += w * faceforward(normalize(nk), view, normalize(nk));
    albedo += w * (uHasAlbedo ? albedoAt(q.xy, l) : vec4(1.0));
    wsum += w;
}

// The surface at p, seen along `dir` (texture space): object-space unit normal (zero where none is stored,
// facing against dir) and albedo, blended over the axes whose nearest layer is within a texel of the
// nearest of all, weighted by nearness and by how squarely each axis sees its layer.
void surfaceAxes(vec3 p, vec3 dir, out vec3 n, out vec4 albedo) {
    vec3 view = transpose(uToUvw) * dir;  // object space: each axis's normal is turned to face the ray
    int below, l0, l1, l2 = -1;
    float d0, d1, d2 = 3.0;
    columnAt(0, axisPoint(0, p), below, d0, l0);
    columnAt(1, axisPoint(1, p), below, d1, l1);
    if (uAxes > 2) columnAt(2, axisPoint(2, p), below, d2, l2);
    float dmin = min(d0, min(d1, d2));
    n = vec3(0.0);
    albedo = vec4(0.0);
    float wsum = 0.0;
    surfaceAxis(0, p, view, d0, l0, dmin, n, albedo, wsum);
    surfaceAxis(1, p, view, d1, l1, dmin, n, albedo, wsum);
    if (uAxes > 2) surfaceAxis(2, p, view, d2, l2, dmin, n, albedo, wsum);
    // The weighted sum is as long as its weights: where every axis sees the surface at grazing it is
    // short, and callers read a normal shorter than half a unit as "none stored" (facing the viewer).
    n = dot(n, n) > 1e-12 ? normalize(n) : vec3(0.0);
    albedo = wsum > 0.0 ? albedo / wsum : vec4(1.0);
}

#if IMPOSTOR_FAR
// The far variant's surface (instances at most RenderOptions::lod_linear_pixels across: a pixel spans tens of
// texels): the layer the march's hit lies on alone, read in the column where the march found it (gHitAxis,
// gHitLayer, gHitUv), its normal and albedo: one map texel each instead of every axis's column and maps
// (surfaceAxes blends the axes that see the surface within a texel). The 250 000-asteroid ring: 1.11 -> 1.03
// s (docs/benchmarks.md). Where the march solved a crossing on a column that holds no layer (none measured)
// the fragment has no normal (faces the viewer) and albedo 1, as surfaceAxes where no axis holds one; a
// fallback to surfaceAxes would run for every fragment (llvmpipe runs both sides of a branch under a mask).
void farSurface(vec3 dir, out vec3 n, out vec4 albedo) {
    n = vec3(0.0);
    albedo = vec4(1.0);
    if (gHitLayer < 0) return;
    int k = gHitAxis, l = uAxisBase[k] + gHitLayer;
    vec3 nk = uHasNormal ? normalAt(gHitUv, l) : vec3(0.0);
    if (dot(nk, nk) > 0.25) n = faceforward(normalize(nk), transpose(uToUvw) * dir, normalize(nk));
    if (uHasAlbedo) albedo = albedoAt(gHitUv, l);
}
#endif

// The translucent mode's next boundary along q + t l (texture space, l unit) before the bounding sphere,
// where the state `ins` at q changes: t, or -1 when there is none.
float nextBoundaryAxes(vec3 q, vec3 l, bool ins) {
    float exitT = sphereExit(q, l) + 4.0 * uTexel;
    float t;
    return exitT > 0.0 && marchAxes(q, l, 0.0, exitT, uLinearSteps, ins, uBinarySteps, t) ? t : -1.0;
}
