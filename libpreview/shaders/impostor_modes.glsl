// Impostor shader: the modes (included by impostor.frag): the shadow march, the mirror's
// bounce and the refraction through every boundary. p: the hit in texture space; n: its world normal,
// facing the viewer.

// Self-shadowing (paper, section 3): march from just off the surface towards the light through the volume;
// shadowed where that ray meets the solid again before leaving the bounding sphere.
bool inShadow(vec3 p, vec3 n) {
    vec3 l = uToUvw * normalize(mat3(inverse(vModel)) * uLight);  // texture space, unit
    vec3 nt = uToUvw * normalize(mat3(inverse(vModel)) * n);
    vec3 q = p + nt * (2.0 * uTexel) + l * (1.0 * uTexel);
    float exitT = sphereExit(q, l);
#if IMPOSTOR_AXES > 1
    float t;
    return exitT > 0.0 && marchAxes(q, l, 0.0, exitT, uShadowSteps, false, 0, t);
#else
    float ta, tb;
    return exitT > 0.0 && firstSolidSegment(q, l, 0.0, exitT, uShadowSteps, ta, tb);
#endif
}

// Reflective: reflect at the hit and march again inside the volume (local interreflection, the paper's
// Figure 8); what leaves samples the environment. One bounce, lit without shadows.
vec3 reflectedColor(vec3 p, vec3 n, vec3 viewRay, mat3 normalMatrix) {
    vec3 rw = reflect(viewRay, n);
    vec3 rt = normalize(uToUvw * (mat3(inverse(vModel)) * rw));
    vec3 nt = normalize(uToUvw * (mat3(inverse(vModel)) * n));
    vec3 h2;
#if IMPOSTOR_AXES > 1
    vec3 q = p + nt * (2.0 * uTexel) + rt * (3.0 * uTexel);
    float exitT = sphereExit(q, rt);
    float t2;
    if (exitT <= 0.0 || !marchAxes(q, rt, 0.0, exitT, 32, false, 8, t2)) return envColor(rw);
    vec3 n2;
    vec4 a4;
    surfaceAxes(q + rt * t2, rt, n2, a4);
    vec3 a2 = a4.rgb;
#else
    if (!marchTo(p + nt * (2.0 * uTexel) + rt * (3.0 * uTexel), rt, 32, h2)) return envColor(rw);
    int b2 = layersBelow(h2.xy, h2.z);
    int l2 = clamp(b2 > 0 && (b2 >= uLayers || abs(layerDepth(h2.xy, b2 - 1) - h2.z) < abs(layerDepth(h2.xy, b2) - h2.z)) ? b2 - 1 : b2, 0, uLayers - 1);
    vec3 n2 = uHasNormal ? normalAt(h2.xy, l2) : -rw;
    vec3 a2 = uHasAlbedo ? albedoAt(h2.xy, l2).rgb : vec3(1.0);
#endif
    n2 = uHasNormal && dot(n2, n2) > 0.25 ? normalize(normalMatrix * n2) : -rw;
    if (dot(n2, rw) > 0.0) n2 = -n2;
    return lambert(a2, n2, uLight, uAmbient);
}

// Translucent: refract at the entry, then march to each boundary the ray meets in turn (nextBoundary),
// refract there by Snell's law or reflect totally where it has no solution, until the ray leaves the
// bounding sphere or has had uMaxBounces events. Light is tinted once by the entry's albedo and attenuated
// over the distance travelled inside (Beer-Lambert); what leaves samples the environment. `path`: the world
// direction leaving the volume and the world distance inside.
vec3 refractedColor(vec3 p, vec3 d, vec3 n, vec3 albedo, out vec4 path) {
    vec3 l = normalize(d);
    vec3 nt = normalize(uToUvw * normalize(mat3(inverse(vModel)) * n));
    vec3 pos = p;
    bool ins = false;
    float insideLen = 0.0;  // texture units
    int events = 0;
    for (int iter = 0; iter < 64; ++iter) {
        if (dot(nt, l) > 0.0) nt = -nt;
        vec3 r = refract(l, nt, ins ? uIor : 1.0 / uIor);
        if (dot(r, r) == 0.0) r = reflect(l, nt);
        else ins = !ins;
        l = normalize(r);
        if (++events >= uMaxBounces) break;
        // Step off the boundary until the atlas agrees with the side the ray is now on (near a texel edge
        // the nearest column may still say otherwise); where it never does within 8 texels (a part thinner
        // than that) the atlas's own state holds from there.
        vec3 q = pos + l * uTexel;
        for (int k = 0; k < 8 && inside(q) != ins; ++k) q += l * uTexel;
        ins = inside(q);
#if IMPOSTOR_AXES > 1
        float t = nextBoundaryAxes(q, l, ins);
#else
        bool side;
        vec3 np;
        float t = nextBoundary(q, l, ins, side, np);
#endif
        if (t < 0.0) {
            // No boundary before the bounding sphere: the ray leaves there (still inside means the march
            // missed the exit; its distance counts up to the sphere).
            if (ins) insideLen += 2.0 * uTexel + max(0.0, sphereExit(q, l));
            break;
        }
        vec3 next = q + l * t;
        if (ins) insideLen += length(next - pos);
#if IMPOSTOR_AXES > 1
        vec3 no;
        vec4 unused;
        surfaceAxes(next, l, no, unused);
#else
        int lay;
        vec3 no = boundaryNormal(np, side, lay);
#endif
        nt = dot(no, no) > 0.25 ? normalize(uToUvw * no) : -l;
        pos = next;
    }
    vec3 exitW = normalize(mat3(vModel) * (transpose(uToUvw) * l));
    float insideW = insideLen * 2.0 * uHalfSize * length(vModel[0].xyz);
    path = vec4(exitW, insideW);
    return albedo * exp(-uAbsorption * insideW) * envColor(exitW);
}
