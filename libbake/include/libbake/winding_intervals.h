// Solid intervals along a ray from its sorted crossings, by a winding counter: a front-facing crossing
// adds one, a back-facing one subtracts one; an interval starts where the count leaves 0 and ends where it
// returns to 0. Interpenetrating parts, nested shells and duplicated faces come out as their union.
//
// Open surfaces (the "thin-shell" rule). A crossing the counter cannot pair -- a back face met while
// outside, or the crossings of an interval that is still open when the ray leaves the volume -- is a
// surface without a matching other side: a card, a leaf, an open scan. It becomes a shell of thickness
// `shell_thickness` on the side of the surface its normal points away from (behind a front face, in front
// of a back face), and counting restarts after it. Any interval thinner than `shell_thickness` (a sheet
// modelled as two coincident opposite faces) is widened to it about its middle. Overlaps are merged.
//
// Open pieces from topology. Where the mesh's topology says a triangle's piece has a boundary (an open
// scan, a pot without its lid, a card), pairing its crossings would fill whatever the ray passes between
// them -- a pot's inside from one wall to the other. Crossings of such triangles are not counted: each is
// a shell on its own (ShellRule::open_triangles), so only closed pieces enclose volume. A closed piece the
// topology finds inside out (ShellRule::inside_out_triangles) is counted as if wound the right way round.
#pragma once

#include <cstdint>
#include <vector>

#include "libtrace/scene.h"

namespace libbake {

struct Interval {
    float start = 0.0f, end = 0.0f;
    uint32_t start_hit = 0, end_hit = 0;  // indices into the crossings; the surfaces at each end
};

struct IntervalStats {
    uint32_t unmatched_hits = 0;  // crossings that became thin shells (either rule)
    uint32_t open_piece_hits = 0;  // of which, crossings of an open piece's triangles
    uint32_t widened = 0;         // intervals widened to the shell thickness
};

struct ShellRule {
    float thickness = 0.0f;                   // of a shell, in the ray's units
    const uint8_t* open_triangles = nullptr;  // per triangle, 1: its piece is open (openTriangles); null:
                                              // every crossing is counted
    const uint8_t* inside_out_triangles = nullptr;  // per triangle, 1: its piece is wound the wrong way round
                                                    // (trianglePieces): its crossings count with their facing
                                                    // reversed, so it bakes solid; null: none
};

// `hits` sorted and merged (libtrace::Scene::allHits). Appends to `out` after clearing it.
void windingIntervals(const std::vector<libtrace::Hit>& hits, const ShellRule& shell, std::vector<Interval>& out,
                      IntervalStats& stats);

// Reduces `intervals` to at most `max_intervals` by closing the smallest gaps between neighbours, so the
// first entry and the last exit -- what the silhouette and the outside surfaces depend on -- are kept.
// Returns true when something was merged.
bool fitIntervals(std::vector<Interval>& intervals, size_t max_intervals);

}  // namespace libbake
