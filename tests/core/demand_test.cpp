#include <gtest/gtest.h>

#include "fvg/core/demand.h"

namespace fvg {
namespace {

int Half(int even) {
  FVG_DEMAND(even % 2 == 0, "Half() of the odd number " + std::to_string(even));
  return even / 2;
}

// A broken invariant is a bug: the process ends with the file, line and message, not with an
// exception a caller could report as the user's error.
TEST(DemandDeathTest, AbortsWithFileLineAndMessage) {
  EXPECT_EQ(Half(8), 4);
  EXPECT_DEATH(Half(7), "internal error at .*demand_test\\.cpp:9: Half\\(\\) of the odd number 7 \\(failed: even % 2 == 0\\)");
}

}  // namespace
}  // namespace fvg
