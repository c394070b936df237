// Winding intervals from synthetic crossings: every rule of libbake/winding_intervals.h.
#include <gtest/gtest.h>

#include "libbake/winding_intervals.h"

using libbake::Interval;
using libtrace::Hit;

namespace {

// Crossing k hits triangle k.
std::vector<Hit> hits(std::initializer_list<std::pair<float, bool>> list) {
    std::vector<Hit> h;
    for (auto [t, front] : list) {
        Hit x;
        x.t = t;
        x.front = front;
        x.triangle = uint32_t(h.size());
        h.push_back(x);
    }
    return h;
}

std::vector<Interval> run(const std::vector<Hit>& h, float shell, libbake::IntervalStats* stats = nullptr,
                          const std::vector<uint8_t>& open = {}) {
    std::vector<Interval> out;
    libbake::IntervalStats s;
    libbake::windingIntervals(h, libbake::ShellRule{shell, open.empty() ? nullptr : open.data()}, out, s);
    if (stats) *stats = s;
    return out;
}

}  // namespace

TEST(Winding, OnePairIsOneInterval) {
    auto iv = run(hits({{0.2f, true}, {0.7f, false}}), 0.01f);
    ASSERT_EQ(iv.size(), 1u);
    EXPECT_FLOAT_EQ(iv[0].start, 0.2f);
    EXPECT_FLOAT_EQ(iv[0].end, 0.7f);
    EXPECT_EQ(iv[0].start_hit, 0u);
    EXPECT_EQ(iv[0].end_hit, 1u);
}

TEST(Winding, InterpenetratingSolidsGiveTheirUnion) {
    // Two overlapping solids: in, in, out, out -> one interval.
    auto iv = run(hits({{0.1f, true}, {0.3f, true}, {0.5f, false}, {0.8f, false}}), 0.01f);
    ASSERT_EQ(iv.size(), 1u);
    EXPECT_FLOAT_EQ(iv[0].start, 0.1f);
    EXPECT_FLOAT_EQ(iv[0].end, 0.8f);
}

TEST(Winding, HollowShellGivesTwoIntervals) {
    // Outer sphere outward, inner sphere inward: in (outer), out (inner, back face), in (inner), out (outer).
    auto iv = run(hits({{0.1f, true}, {0.3f, false}, {0.6f, true}, {0.9f, false}}), 0.01f);
    ASSERT_EQ(iv.size(), 2u);
    EXPECT_FLOAT_EQ(iv[0].end, 0.3f);
    EXPECT_FLOAT_EQ(iv[1].start, 0.6f);
}

TEST(Winding, UnmatchedBackFaceIsAShellBeforeIt) {
    libbake::IntervalStats st;
    auto iv = run(hits({{0.5f, false}}), 0.02f, &st);
    ASSERT_EQ(iv.size(), 1u);
    EXPECT_FLOAT_EQ(iv[0].start, 0.48f);
    EXPECT_FLOAT_EQ(iv[0].end, 0.5f);
    EXPECT_EQ(st.unmatched_hits, 1u);
}

TEST(Winding, UnclosedFrontFaceIsAShellBehindIt) {
    libbake::IntervalStats st;
    auto iv = run(hits({{0.2f, true}, {0.4f, true}, {0.6f, false}}), 0.02f, &st);
    // The first front face never closes: it becomes a shell, then counting restarts with 0.4 .. 0.6.
    ASSERT_EQ(iv.size(), 2u);
    EXPECT_FLOAT_EQ(iv[0].start, 0.2f);
    EXPECT_FLOAT_EQ(iv[0].end, 0.22f);
    EXPECT_FLOAT_EQ(iv[1].start, 0.4f);
    EXPECT_FLOAT_EQ(iv[1].end, 0.6f);
    EXPECT_EQ(st.unmatched_hits, 1u);
}

TEST(Winding, CoincidentOppositeFacesAreWidened) {
    libbake::IntervalStats st;
    auto iv = run(hits({{0.5f, true}, {0.5f, false}}), 0.02f, &st);
    ASSERT_EQ(iv.size(), 1u);
    EXPECT_NEAR(iv[0].start, 0.49f, 1e-6f);
    EXPECT_NEAR(iv[0].end, 0.51f, 1e-6f);
    EXPECT_EQ(st.widened, 1u);
    EXPECT_EQ(st.unmatched_hits, 0u);
}

TEST(Winding, OverlappingShellsMerge) {
    auto iv = run(hits({{0.50f, true}, {0.51f, true}}), 0.05f);
    // Both become shells after restarting; they overlap and merge into one interval.
    ASSERT_EQ(iv.size(), 1u);
    EXPECT_FLOAT_EQ(iv[0].start, 0.50f);
    EXPECT_FLOAT_EQ(iv[0].end, 0.56f);
}

TEST(Winding, EmptyRayHasNoInterval) {
    EXPECT_TRUE(run({}, 0.01f).empty());
}

TEST(Winding, ResultIsAlwaysEvenAndSorted) {
    // Any sequence of facings must give disjoint, increasing intervals (an even count of boundaries).
    for (unsigned pattern = 0; pattern < 256; ++pattern) {
        std::vector<Hit> h;
        for (int k = 0; k < 8; ++k) {
            Hit x;
            x.t = 0.1f + 0.1f * float(k);
            x.front = (pattern >> k) & 1;
            h.push_back(x);
        }
        auto iv = run(h, 0.01f);
        for (size_t k = 0; k < iv.size(); ++k) {
            EXPECT_LT(iv[k].start, iv[k].end);
            if (k) {
                EXPECT_LT(iv[k - 1].end, iv[k].start) << "pattern " << pattern;
            }
        }
    }
}

TEST(FitIntervals, ClosesSmallestGapsKeepingOuterSurfaces) {
    std::vector<Interval> iv = {
        {0.1f, 0.2f, 0, 1}, {0.25f, 0.3f, 2, 3}, {0.5f, 0.6f, 4, 5}, {0.9f, 0.95f, 6, 7}};
    EXPECT_TRUE(libbake::fitIntervals(iv, 2));
    ASSERT_EQ(iv.size(), 2u);
    // Gaps were 0.05, 0.2, 0.3: the two smallest close.
    EXPECT_FLOAT_EQ(iv[0].start, 0.1f);
    EXPECT_FLOAT_EQ(iv[0].end, 0.6f);
    EXPECT_EQ(iv[0].end_hit, 5u);
    EXPECT_FLOAT_EQ(iv[1].start, 0.9f);
    EXPECT_FLOAT_EQ(iv[1].end, 0.95f);
    EXPECT_FALSE(libbake::fitIntervals(iv, 2));
}

TEST(Winding, AnOpenPiecesCrossingsAreShellsNotAPair) {
    // A pot's two walls (an open piece): counted, they would fill the pot from wall to wall.
    const auto h = hits({{0.2f, true}, {0.8f, false}});
    ASSERT_EQ(run(h, 0.01f).size(), 1u);
    libbake::IntervalStats st;
    auto iv = run(h, 0.01f, &st, {1, 1});
    ASSERT_EQ(iv.size(), 2u);
    EXPECT_FLOAT_EQ(iv[0].start, 0.2f);  // behind the front face
    EXPECT_FLOAT_EQ(iv[0].end, 0.21f);
    EXPECT_FLOAT_EQ(iv[1].start, 0.79f);  // before the back face
    EXPECT_FLOAT_EQ(iv[1].end, 0.8f);
    EXPECT_EQ(st.open_piece_hits, 2u);
    EXPECT_EQ(st.unmatched_hits, 2u);
}

TEST(Winding, AClosedPieceInsideAnOpenOneKeepsItsVolume) {
    // Open walls at 0.1 and 0.9 around a closed solid from 0.4 to 0.6.
    auto iv = run(hits({{0.1f, true}, {0.4f, true}, {0.6f, false}, {0.9f, false}}), 0.01f, nullptr, {1, 0, 0, 1});
    ASSERT_EQ(iv.size(), 3u);
    EXPECT_FLOAT_EQ(iv[1].start, 0.4f);
    EXPECT_FLOAT_EQ(iv[1].end, 0.6f);
    EXPECT_EQ(iv[1].start_hit, 1u);
    EXPECT_EQ(iv[1].end_hit, 2u);
}

TEST(Winding, AnOpenPiecesCrossingIsCountedOnceWhenCountingRestarts) {
    // A closed piece's front face with no partner restarts the count after it; the open crossing behind
    // it must give one shell, not one per pass.
    libbake::IntervalStats st;
    auto iv = run(hits({{0.1f, true}, {0.5f, false}}), 0.01f, &st, {0, 1});
    ASSERT_EQ(iv.size(), 2u);
    EXPECT_FLOAT_EQ(iv[0].end, 0.11f);
    EXPECT_FLOAT_EQ(iv[1].start, 0.49f);
    EXPECT_EQ(st.open_piece_hits, 1u);
    EXPECT_EQ(st.unmatched_hits, 2u);
}

TEST(Winding, AnOpenSheetModelledBackToBackIsOneSheet) {
    // Both copies of a two-sided card (an open piece each): one sheet, widened about its middle as the
    // counter widens coincident faces -- not a shell behind each copy, twice as thick.
    libbake::IntervalStats st;
    auto iv = run(hits({{0.5f, true}, {0.5f, false}}), 0.02f, &st, {1, 1});
    ASSERT_EQ(iv.size(), 1u);
    EXPECT_FLOAT_EQ(iv[0].start, 0.49f);
    EXPECT_FLOAT_EQ(iv[0].end, 0.51f);
    EXPECT_EQ(st.open_piece_hits, 2u);
    // Further apart than a shell: two sheets.
    EXPECT_EQ(run(hits({{0.5f, true}, {0.55f, false}}), 0.02f, nullptr, {1, 1}).size(), 2u);
}
