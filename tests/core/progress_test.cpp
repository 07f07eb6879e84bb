// fvg::Progress with an injected clock and sink: the elapsed time, the rate and the eta of each
// line are the hand-computed values for the injected times; lines are rate-limited (the first
// and the last step always print) and nothing prints when disabled or globally off.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fvg/core/progress.h"

namespace fvg {
namespace {

struct FakeConsole {
  double now = 100.0;  // seconds on the fake clock
  std::vector<std::string> lines;
  Progress Make(const std::string& task, std::size_t total, const std::string& unit, bool enabled = true) {
    return Progress(task, total, enabled, unit, [this] { return now; },
                    [this](const std::string& line) { lines.push_back(line); });
  }
};

TEST(Progress, FormatsDurationsAndRates) {
  EXPECT_EQ(Progress::FormatDuration(0.0), "0.0 s");
  EXPECT_EQ(Progress::FormatDuration(0.44), "0.4 s");
  EXPECT_EQ(Progress::FormatDuration(12.34), "12.3 s");
  EXPECT_EQ(Progress::FormatDuration(125.0), "2 min 05 s");
  EXPECT_EQ(Progress::FormatDuration(3720.0), "1 h 02 min");
  EXPECT_EQ(Progress::FormatDuration(-1.0), "0.0 s");
  EXPECT_EQ(Progress::FormatRate(57.14), "57.1");
  EXPECT_EQ(Progress::FormatRate(0.5234), "0.523");
  EXPECT_EQ(Progress::FormatRate(250.4), "250");
  EXPECT_EQ(Progress::FormatRate(12345.0), "1.2e+04");
}

TEST(Progress, LineHasElapsedRateAndEta) {
  // 120 of 300 pairs in 2.0 s: 60 pairs/s, the remaining 180 take 3 s.
  EXPECT_EQ(Progress::FormatLine("matching", 120, 300, false, "pairs", 2.0, ""),
            "[matching] 120/300 pairs, 2.0 s, 60.0 pairs/s, eta 3.0 s");
  EXPECT_EQ(Progress::FormatLine("ba", 10, 100, true, "iterations", 4.0, "cost 1.5"),
            "[ba] 10/100 iterations, 4.0 s, 2.50 iterations/s, eta <= 36.0 s: cost 1.5");
  // Unknown total: count and rate only. Nothing done yet: no rate.
  EXPECT_EQ(Progress::FormatLine("tracing", 5000, 0, false, "edges", 2.0, ""), "[tracing] 5000 edges, 2.0 s, 2500 edges/s");
  EXPECT_EQ(Progress::FormatLine("views", 0, 10, false, "", 0.5, "starting"), "[views] 0/10, 0.5 s: starting");
}

TEST(Progress, StepsUseTheClockAndAreRateLimited) {
  FakeConsole console;
  Progress progress = console.Make("carving", 40, "slabs");
  console.now += 1.0;
  progress.Step(4);   // first step: printed
  console.now += 0.1;
  progress.Step(5);   // 0.1 s later: dropped
  console.now += 0.9;
  progress.Add(5);    // 10 of 40 after 2 s: 5 slabs/s, 30 left = 6 s
  console.now += 0.05;
  progress.Step(40);  // the last step always prints
  console.now += 0.05;
  progress.Done("occupied 123");
  ASSERT_EQ(console.lines.size(), 4u);
  EXPECT_EQ(console.lines[0], "[carving] 4/40 slabs, 1.0 s, 4.00 slabs/s, eta 9.0 s");
  EXPECT_EQ(console.lines[1], "[carving] 10/40 slabs, 2.0 s, 5.00 slabs/s, eta 6.0 s");
  EXPECT_EQ(console.lines[2], "[carving] 40/40 slabs, 2.0 s, 19.5 slabs/s");
  EXPECT_EQ(console.lines[3], "[carving] done: 40 slabs in 2.1 s (19.0 slabs/s), occupied 123");
  EXPECT_NEAR(progress.ElapsedSeconds(), 2.1, 1e-9);
  EXPECT_EQ(progress.Count(), 40u);
}

TEST(Progress, QuickWorkStaysSilent) {
  FakeConsole console;
  {
    Progress quick = console.Make("hull", 10, "views");
    quick.SetFirstLineAfter(1.0);
    console.now += 0.5;
    quick.Step(10);  // the last step, but only 0.5 s in
    quick.Done();
  }
  EXPECT_TRUE(console.lines.empty());
  Progress slow = console.Make("hull", 10, "views");
  slow.SetFirstLineAfter(1.0);
  console.now += 0.9;
  slow.Step(3);
  console.now += 0.6;
  slow.Step(6);  // 6 in 1.5 s: 4 views/s, 4 left = 1 s
  slow.Done();
  ASSERT_EQ(console.lines.size(), 2u);
  EXPECT_EQ(console.lines[0], "[hull] 6/10 views, 1.5 s, 4.00 views/s, eta 1.0 s");
  EXPECT_EQ(console.lines[1], "[hull] done: 6 views in 1.5 s (4.00 views/s)");
}

TEST(Progress, ExcludedTimeIsNotCounted) {
  FakeConsole console;
  Progress progress = console.Make("solves", 4, "solves");
  console.now += 3.0;
  progress.Exclude(1.0);  // 1 s of another step's work in between
  progress.Add();         // 1 solve in 2 s: 3 left = 6 s
  ASSERT_EQ(console.lines.size(), 1u);
  EXPECT_EQ(console.lines[0], "[solves] 1/4 solves, 2.0 s, 0.500 solves/s, eta 6.0 s");
  EXPECT_NEAR(progress.ElapsedMs(), 2000.0, 1e-6);
}

TEST(Progress, SilentWhenDisabledOrGloballyOff) {
  FakeConsole console;
  Progress disabled = console.Make("a", 2, "", false);
  disabled.Step(1);
  disabled.Step(2);
  disabled.Done();
  EXPECT_FALSE(disabled.Active());
  Progress enabled = console.Make("b", 2, "");
  Progress::SetGlobalEnabled(false);
  enabled.Step(2);
  enabled.Done();
  EXPECT_FALSE(enabled.Active());
  Progress::SetGlobalEnabled(true);
  EXPECT_TRUE(console.lines.empty());
  EXPECT_EQ(enabled.Count(), 2u);  // still counted
  enabled.Done();
  EXPECT_EQ(console.lines.size(), 1u);
}

}  // namespace
}  // namespace fvg
