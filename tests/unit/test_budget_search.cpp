// bake --screen-size: the search's resolution ladder and the target parser (no GL, no shared models).
#include <gtest/gtest.h>

#include "libbake/error.h"
#include "libpreview/budget.h"

TEST(BakeBudget, ResolutionsAndTargets) {
    EXPECT_DOUBLE_EQ(libpreview::defaultBudgetIou(64), 1.0 - 4.0 / 64.0);
    EXPECT_DOUBLE_EQ(libpreview::defaultBudgetIou(128), 1.0 - 4.0 / 128.0);
    EXPECT_DOUBLE_EQ(libpreview::defaultBudgetIou(2048), 0.995);
    EXPECT_EQ(libpreview::budgetResolutions(64), (std::vector<int>{16, 24, 32, 48, 64, 96, 128}));
    EXPECT_EQ(libpreview::budgetResolutions(16), (std::vector<int>{16, 24, 32}));
    EXPECT_EQ(libpreview::budgetResolutions(100).back(), 256);  // the first at or above 200
    EXPECT_EQ(libpreview::budgetResolutions(2048).back(), 4096);

    libpreview::BudgetTarget t;
    std::string why;
    ASSERT_TRUE(libpreview::parseTarget("iou=0.99,depth_p95=0.005,normal=3,albedo=30", t, why)) << why;
    EXPECT_EQ(t.iou, 0.99);
    EXPECT_DOUBLE_EQ(t.depth_p95, 0.005);
    EXPECT_DOUBLE_EQ(t.normal_deg, 3.0);
    ASSERT_TRUE(t.albedo_psnr.has_value());
    EXPECT_DOUBLE_EQ(*t.albedo_psnr, 30.0);
    libpreview::BudgetTarget d;
    ASSERT_TRUE(libpreview::parseTarget("normal=10", d, why));
    EXPECT_EQ(d.iou, libpreview::BudgetTarget{}.iou);  // the keys not given keep the defaults
    EXPECT_DOUBLE_EQ(d.normal_deg, 10.0);
    for (const char* bad : {"iou", "iou=", "iou=1.5", "iou=0.9x", "depth_p95=-1", "normal=nan", "speed=3", "=1"}) {
        libpreview::BudgetTarget x;
        why.clear();
        EXPECT_FALSE(libpreview::parseTarget(bad, x, why)) << bad;
        EXPECT_FALSE(why.empty()) << bad;
        EXPECT_EQ(x.iou, libpreview::BudgetTarget{}.iou) << bad;  // untouched on failure
    }
}
