#include "server/rotation_spread_watch.h"

#include <gtest/gtest.h>

namespace hapfem::server {
namespace {

TEST(RotationSpreadWatchTest, SaysOnceWhenTheSpreadRisesAboveAndOnceWhenItIsBack) {
  RotationSpreadWatch watch;
  EXPECT_FALSE(watch.Update(0.05, 0.1, 4));
  const auto above = watch.Update(0.15, 0.1, 4);
  ASSERT_TRUE(above);
  EXPECT_TRUE(above->above);
  EXPECT_NE(above->line.find("rotation spread 0.15 rad exceeds groups.rotation_tolerance_rad = "
                             "0.1: the body deforms beyond what its 4 groups represent"),
            std::string::npos)
      << above->line;
  EXPECT_FALSE(watch.Update(0.2, 0.1, 4));    // still above: said already
  EXPECT_FALSE(watch.Update(0.095, 0.1, 4));  // within, but not by the 10 % margin
  EXPECT_FALSE(watch.Update(0.105, 0.1, 4));
  const auto back = watch.Update(0.08, 0.1, 4);
  ASSERT_TRUE(back);
  EXPECT_FALSE(back->above);
  EXPECT_FALSE(watch.Update(0.05, 0.1, 4));
}

TEST(RotationSpreadWatchTest, ANewSceneStartsWithin) {
  RotationSpreadWatch watch;
  ASSERT_TRUE(watch.Update(0.3, 0.1, 2));
  watch.Reset();
  EXPECT_FALSE(watch.Update(0.05, 0.1, 2));  // no "back within" for a scene that never left it
  EXPECT_TRUE(watch.Update(0.3, 0.1, 2));
}

}  // namespace
}  // namespace hapfem::server
