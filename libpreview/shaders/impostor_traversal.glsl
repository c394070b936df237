// Impostor shader: traversal (included by impostor.frag). Rays in texture space against the
// layers: clipped to the bounding sphere, cut into linear segments each tested against the column under its
// midpoint, the first hit bisected, then solved exactly on the layer it crosses.

// Where the ray q + t l (l unit) leaves the bounding sphere: t (0 or less when it is already outside).
float sphereExit(vec3 q, vec3 l) {
    vec3 qc = q - 0.5;
    float bq = dot(qc, l), cq = dot(qc, qc) - uSphereRadius * uSphereRadius;
    return -bq + sqrt(max(bq * bq - cq, 0.0));
}

// The ray o + t d (d any length) clipped to the bounding sphere: [t0, t1]; false when it misses. A
// perspective ray does not start behind the eye (the quad corner is at t = 0, the eye at t = -1).
bool clipToSphere(vec3 o, vec3 d, out float t0, out float t1) {
    vec3 oc = o - 0.5;
    float a = dot(d, d), b = dot(oc, d), c = dot(oc, oc) - uSphereRadius * uSphereRadius;
    float disc = b * b - a * c;
    if (disc <= 0.0) return false;
    float sq = sqrt(disc);
    t0 = (-b - sq) / a;
    t1 = (-b + sq) / a;
    if (!uOrtho) t0 = max(t0, -1.0);
    return t1 > t0;
}

// The ray o + t d (d any length) clipped to the box [lo, hi] (texture space): false when it misses.
bool clipToBox(vec3 o, vec3 d, vec3 lo, vec3 hi, inout float t0, inout float t1) {
    vec3 inv = 1.0 / mix(d, vec3(1e-30), vec3(lessThan(abs(d), vec3(1e-30))));
    vec3 ta = (lo - o) * inv, tb = (hi - o) * inv;
    vec3 near = min(ta, tb), far = max(ta, tb);
    t0 = max(t0, max(near.x, max(near.y, near.z)));
    t1 = min(t1, min(far.x, min(far.y, far.z)));
    return t1 > t0;
}

// The ray o + t d clipped to this frame's box (vBoxLo, vBoxHi: uBounds' in texture space, with the box proxy;
// else the cube, which holds the bounding sphere): false when it misses the box. The box holds every covered
// column's cell and layers and a texel more (libbake::boundsTexture), so everything a march can find lies in
// it; a linear march then spends its steps where the solid can be, not across the whole sphere.
bool clipToFrameBox(vec3 o, vec3 d, inout float t0, inout float t1) { return clipToBox(o, d, vBoxLo, vBoxHi, t0, t1); }

// The ray o + t d (o and d along four directions each) clipped to four slabs [lo, hi].
void clipToSlabs(vec4 o, vec4 d, vec4 lo, vec4 hi, inout float t0, inout float t1) {
    vec4 inv = 1.0 / mix(d, vec4(1e-30), vec4(lessThan(abs(d), vec4(1e-30))));
    vec4 ta = (lo - o) * inv, tb = (hi - o) * inv;
    vec4 near = min(ta, tb), far = max(ta, tb);
    t0 = max(t0, max(max(near.x, near.y), max(near.z, near.w)));
    t1 = min(t1, min(min(far.x, far.y), min(far.z, far.w)));
}

// The ray o + t d clipped to the frame's 26-DOP less its box (impostor.vert's vDop: the ten slabs across the
// box's edges and corners, which libpreview computes at load from every covered column's cell, as the box,
// widened by a texel along each axis): false when it misses. Around a rounded solid the box's corners are
// empty; rays through them miss, and a linear march no longer steps along them.
bool clipToDop(vec3 o, vec3 d, inout float t0, inout float t1) {
    clipToSlabs(vec4(o.x + o.y, o.x - o.y, o.x + o.z, o.x - o.z), vec4(d.x + d.y, d.x - d.y, d.x + d.z, d.x - d.z),
                vDopLoA, vDopHiA, t0, t1);
    clipToSlabs(vec4(o.y + o.z, o.y - o.z, o.x + o.y + o.z, o.x + o.y - o.z),
                vec4(d.y + d.z, d.y - d.z, d.x + d.y + d.z, d.x + d.y - d.z), vDopLoB, vDopHiB, t0, t1);
    vec2 oc = vec2(o.x - o.y + o.z, -o.x + o.y + o.z), dc = vec2(d.x - d.y + d.z, -d.x + d.y + d.z);
    clipToSlabs(vec4(oc, oc), vec4(dc, dc), vec4(vDopC.xy, vDopC.xy), vec4(vDopC.zw, vDopC.zw), t0, t1);
    return t1 > t0;
}

// The view ray's span inside the 26-DOP (viewHit; [-1e30, 1e30] for every other ray): a linear march keeps the
// steps it would take across the box and skips those outside this span, which hold nothing it can find.
vec2 gSpan = vec2(-1e30, 1e30);

// The steps [first, end) of a linear march of `steps` over [t0, t1] that overlap gSpan.
ivec2 spanSteps(float t0, float t1, int steps) {
    float len = (t1 - t0) / float(steps);
    if (!(len > 0.0)) return ivec2(0, steps);
    return ivec2(clamp(int(floor((gSpan.x - t0) / len)), 0, steps), clamp(int(ceil((gSpan.y - t0) / len)), 0, steps));
}

// The ray o + t d clipped to the atlas's cube [0, 1]^3 (nothing is baked outside it): false when it misses.
bool clipToCube(vec3 o, vec3 d, inout float t0, inout float t1) { return clipToBox(o, d, vec3(0.0), vec3(1.0), t0, t1); }

// Does the segment a-b meet the solid in the column under its midpoint?
bool segmentHits(vec3 a, vec3 b) {
    vec2 uv = 0.5 * (a.xy + b.xy);
    float lo = min(a.z, b.z), hi = max(a.z, b.z);
    int below = 0;
    bool between = false;
    int slices = (uLayers + 3) / 4;
    bool more;
    vec4 d = wholeSlice(uv, 0, more);
    for (int s = 0; s < slices + IMPOSTOR_PAIRS; ++s) {
        if (s > 0) d = columnSlice(uv, 0, s);
        below += int(d.x < lo) + int(d.y < lo) + int(d.z < lo) + int(d.w < lo);
        between = between || any(bvec4(vec4(greaterThan(d, vec4(lo))) * vec4(lessThan(d, vec4(hi)))));
        if (columnEnds(d, s, more)) break;  // the rest of the column is empty
    }
    return (below & 1) == 1 || between;
}

// Where the ray from a to b (in the column under their midpoint) first crosses a layer, as a fraction of
// the segment in [0, 1]; -1 when it crosses none (it entered through the column's side, or starts inside).
// A slice at a time, four layers in one read (a column's layers increase and unused ones hold 1, so the
// layers below 1 are those before the first that is not).
float firstCrossing(vec3 a, vec3 b) {
    vec2 uv = 0.5 * (a.xy + b.xy);
    float best = 2.0;
    bool more;
    vec4 d = wholeSlice(uv, 0, more);
    for (int s = 0; s < (uLayers + 3) / 4 + IMPOSTOR_PAIRS; ++s) {
        if (s > 0) d = columnSlice(uv, 0, s);
        vec4 f = (d - a.z) / (b.z - a.z);
        bvec4 at = bvec4(vec4(lessThan(d, vec4(1.0))) * vec4(greaterThanEqual(f, vec4(0.0))) * vec4(lessThanEqual(f, vec4(1.0))));
        vec4 g = mix(vec4(2.0), f, at);
        best = min(best, min(min(g.x, g.y), min(g.z, g.w)));
        if (columnEnds(d, s, more)) break;
    }
    return best > 1.0 ? -1.0 : best;
}

// The first of `steps` equal segments of o + t d over [t0, t1] that meets the solid (it ends inside, or
// segmentHits): its ends ta, tb; false when none does. Ending inside catches entries through a column's
// side that the midpoint column cannot see.
bool firstSolidSegment(vec3 o, vec3 d, float t0, float t1, int steps, out float ta, out float tb) {
    ta = t0;
    tb = t0;
#if IMPOSTOR_MARCH == 1
    // Hierarchical: the segments are the voxels the pyramid walk hands over, each in one column (`steps`
    // is not used).
    if (!clipToCube(o, d, t0, t1)) return false;
    float t = t0, tSafe = t0;
    int level = walkStart();
    while (nextCandidate(o, d, false, t1, t, level, tSafe, ta, tb)) {
        // Smooth depths vary inside a voxel's column: its quarters, each against the surface under its own
        // midpoint; a block above the voxels (level of detail) spans several columns: its halves (nearest
        // depths: a voxel at once). Past the fetch budget the walk hands over blocks of the level it had
        // reached (nextCandidate): each is one segment, tested by the column under its midpoint; past twice the
        // budget it is the segment that meets the solid.
        if (gBudgetHit) return true;
        int parts = overBudget() ? 1 : (uSmooth ? 4 : (level > 0 ? 2 : 1));
        float len = (tb - ta) / float(parts), t1q = tb;
        for (int q = 0; q < parts; ++q) {
            ta = t1q - len * float(parts - q);
            tb = ta + len;
            if (inside(o + d * tb) || segmentHits(o + d * ta, o + d * tb)) return true;
        }
    }
    return false;
#else
    float len = (t1 - t0) / float(steps);
    ivec2 span = spanSteps(t0, t1, steps);
    for (int i = span.x; i < span.y; ++i) {
        ta = t0 + len * float(i);
        tb = t0 + len * float(i + 1);
        if (inside(o + d * tb) || segmentHits(o + d * ta, o + d * tb)) return true;
    }
    return false;
#endif
}

// Bisection on the inside test: narrows [ta, tb] around the place where o + t d stops being `ins`.
void bisect(vec3 o, vec3 d, bool ins, int steps, inout float ta, inout float tb) {
    for (int k = 0; k < steps; ++k) {
        float tm = 0.5 * (ta + tb);
        if (inside(o + d * tm) != ins) tb = tm;
        else ta = tm;
    }
}

// The first point where the ray q + t l (texture space, l unit) meets the solid before leaving the bounding
// sphere, `steps` segments and 8 bisection steps; false when it does not.
bool marchTo(vec3 q, vec3 l, int steps, out vec3 hit) {
    float exitT = sphereExit(q, l);
    if (exitT <= 0.0) return false;
    float ta, tb;
    if (!firstSolidSegment(q, l, 0.0, exitT, steps, ta, tb)) return false;
    if (inside(q + l * tb)) bisect(q, l, false, 8, ta, tb);
    hit = q + l * tb;
    return true;
}

// Does a layer lie strictly within the w range of the segment a-b, in the column under its midpoint?
bool layerWithin(vec3 a, vec3 b) {
    vec2 uv = 0.5 * (a.xy + b.xy);
    float lo = min(a.z, b.z), hi = max(a.z, b.z);
    int slices = (uLayers + 3) / 4;
    bool more;
    vec4 d = wholeSlice(uv, 0, more);
    for (int s = 0; s < slices + IMPOSTOR_PAIRS; ++s) {
        if (s > 0) d = columnSlice(uv, 0, s);
        if (any(bvec4(vec4(greaterThan(d, vec4(lo))) * vec4(lessThan(d, vec4(hi)))))) return true;
        if (columnEnds(d, s, more)) break;
    }
    return false;
}

// With uSmooth the layers are continuous surfaces: intersect the ray from a to b with each layer's line
// between its depths under a and under b (the parallax-occlusion-mapping step); the smallest root in
// [0, 1] as a fraction of a-b, or -1 when none. (With nearest depths the two columns' layers are steps,
// and a line between them would put a sloped surface where a riser is.)
float pomCrossing(vec3 a, vec3 b) {
    float best = 2.0;
    bool moreA, moreB;
    vec4 da = wholeSlice(a.xy, 0, moreA), db = wholeSlice(b.xy, 0, moreB);
    // A layer is matched with the same layer of the other column: where either column's first slice is in
    // its page (IMPOSTOR_PAIRS), both are taken at iteration 1, the other's pair kept from iteration 0.
    bool either = moreA || moreB;
    vec4 pa = da, pb = db;
    if (either) da = db = vec4(1.0);
    for (int s = 0; s < (uLayers + 3) / 4 + IMPOSTOR_PAIRS; ++s) {
        if (s > 0) {
            da = columnSlice(a.xy, 0, s);
            db = columnSlice(b.xy, 0, s);
            if (IMPOSTOR_PAIRS == 1 && s == 1) {
                da = moreA ? da : pa;
                db = moreB ? db : pb;
            }
        }
        vec4 denom = (b.z - a.z) - (db - da);
        vec4 f = (da - a.z) / denom;
        bvec4 at = bvec4(vec4(lessThan(da, vec4(1.0))) * vec4(lessThan(db, vec4(1.0))) * vec4(greaterThanEqual(abs(denom), vec4(1e-9))) *
                         vec4(greaterThanEqual(f, vec4(0.0))) * vec4(lessThanEqual(f, vec4(1.0))));
        vec4 g = mix(vec4(2.0), f, at);
        best = min(best, min(min(g.x, g.y), min(g.z, g.w)));
        if ((da.w >= 1.0 || db.w >= 1.0) && (s > 0 || !either)) break;
    }
    return best > 1.0 ? -1.0 : best;
}

// Where the inside state `ins` changes between ta and tb along o + t d (the end tb on the other side):
// bisected uBinarySteps times, then solved on the layer the ray crosses (with the smooth filter the POM
// line where both bracket ends are smooth; else in the column of the bracket's solid end, because a line
// across two columns would put a slope where a stair riser is). No layer crossed there: the ray passed
// through the column's side (`sideWall`, a wall parallel to w). `nPoint`: where to read the boundary's
// normal, in the column the crossing was solved in (on the solid's side).
float solveCrossing(vec3 o, vec3 d, bool ins, float ta, float tb, out bool sideWall, out vec3 nPoint) {
    bisect(o, d, ins, uBinarySteps, ta, tb);
    vec3 pa = o + d * ta, pb = o + d * tb;
    vec3 solid = ins ? pa : pb;
    sideWall = false;
    float f = uSmooth && smoothAt(pa.xy, 0) && smoothAt(pb.xy, 0) ? pomCrossing(pa, pb) : -1.0;
    if (f >= 0.0) {
        nPoint = mix(pa, pb, f);
        return mix(ta, tb, f);
    }
    f = ins ? firstCrossing(pa, vec3(pa.xy, pb.z)) : firstCrossing(vec3(pb.xy, pa.z), pb);
    sideWall = f < 0.0;
    nPoint = sideWall ? solid : vec3(solid.xy, mix(pa.z, pb.z, f));
    return sideWall ? tb : mix(ta, tb, f);
}

// The next boundary along q + t l (texture space, l unit) before the ray leaves the bounding sphere,
// where the inside state `ins` at q changes: t, or -1 when there is none. `sideWall` and `nPoint` as for
// solveCrossing.
float nextBoundary(vec3 q, vec3 l, bool ins, out bool sideWall, out vec3 nPoint) {
    sideWall = false;
    nPoint = q;
    // A little past the sphere: where the solid touches it, nearest-texel depths may put the last
    // sample still inside.
    float exitT = sphereExit(q, l) + 4.0 * uTexel;
    if (exitT <= 0.0) return -1.0;
#if IMPOSTOR_MARCH == 1
    float t0 = 0.0, t = 0.0, tSafe = 0.0, ta, tb;
    int level = walkStart();
    if (!clipToCube(q, l, t0, exitT)) return -1.0;
    t = t0;
    while (nextCandidate(q, l, ins, exitT, t, level, tSafe, ta, tb)) {
#else
    float stepS = exitT / float(uLinearSteps);
    for (int i = 0; i < uLinearSteps; ++i) {
        float ta = stepS * float(i), tb = stepS * float(i + 1);
#endif
        vec3 a0 = q + l * ta, a1 = q + l * tb;
        bool flips = inside(a1) != ins;
        if (!flips && !layerWithin(a0, a1)) continue;
        if (flips) return solveCrossing(q, l, ins, ta, tb, sideWall, nPoint);
        // In and out within one segment: the first crossing in the column under its midpoint.
        float f = firstCrossing(a0, a1);
        float tc = f < 0.0 ? 0.5 * (ta + tb) : mix(ta, tb, f);
        nPoint = vec3(0.5 * (a0.xy + a1.xy), q.z + l.z * tc);
        return tc;
    }
    return -1.0;
}
