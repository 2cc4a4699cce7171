// The thread count that follows the load (thread_choice.hpp), fed with made-up timings: which
// count it keeps, when it probes the other, and what a steady machine pays for the probes.
#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <vector>

#include "thread_choice.hpp"

using granular::md::ThreadChoice;

namespace {

// Runs `windows` windows of one second each (the policy's window: 1 s), each at the rate that
// `rate(threads, window)` gives; returns the windows spent on one thread.
int run_windows(ThreadChoice& choice, int windows,
                const std::function<double(int threads, int window)>& rate) {
  int on_one = 0;
  for (int w = 0; w < windows; ++w) {
    const int t = choice.threads();
    on_one += t == 1;
    choice.record(rate(t, w), 1.0);
  }
  return on_one;
}

ThreadChoice::Policy one_second_windows() {
  ThreadChoice::Policy p;
  p.window_seconds = 1.0;
  return p;
}

}  // namespace

// Alone, two threads run twice as fast: the choice stays on two. Its probes of one thread come
// after the first window and then at waits that double from 16 to 128 windows: over 1000
// windows that is the probes at windows 1, 18, 51, 116, 245, 374, 503, 632, 761 and 890, ten of
// 1000, a cost of 1% of the windows at half the rate.
TEST(ThreadChoice, AloneItKeepsTheMostThreadsAndProbesLessAndLess) {
  ThreadChoice choice(2, one_second_windows());
  const int on_one = run_windows(choice, 1000, [](int t, int) { return t == 2 ? 2e8 : 1e8; });
  EXPECT_EQ(choice.threads(), 2);
  EXPECT_EQ(choice.changes(), 0);
  EXPECT_EQ(on_one, 10);
  EXPECT_EQ(choice.probes(), 10);
}

// Beside a busy process, two threads ran at half the rate of one (thread_choice.hpp): the first
// probe moves the run to one thread, and the probes of two that follow lose.
TEST(ThreadChoice, BesideABusyProcessItMovesToOneThread) {
  ThreadChoice choice(2, one_second_windows());
  const int on_one = run_windows(choice, 100, [](int t, int) { return t == 1 ? 9e7 : 4.8e7; });
  EXPECT_EQ(choice.threads(), 1);
  EXPECT_EQ(choice.changes(), 1);
  EXPECT_EQ(on_one, 100 - 1 - (choice.probes() - 1));  // all but the first window and the probes
}

// The load comes and goes: the choice follows it both ways, each within one wait of probes.
TEST(ThreadChoice, ItFollowsTheLoadWhenItComesAndGoes) {
  ThreadChoice choice(2, one_second_windows());
  auto loaded = [](int w) { return w >= 300 && w < 600; };
  int last_two_before_load = -1, first_one_in_load = -1, first_two_after = -1;
  for (int w = 0; w < 900; ++w) {
    const int t = choice.threads();
    if (w < 300 && t == 2) last_two_before_load = w;
    if (loaded(w) && t == 1 && first_one_in_load < 0 && choice.changes() > 0) first_one_in_load = w;
    if (w >= 600 && t == 2 && first_two_after < 0 && choice.changes() > 1) first_two_after = w;
    const double rate = loaded(w) ? (t == 1 ? 9e7 : 4.8e7) : (t == 2 ? 2e8 : 1e8);
    choice.record(rate, 1.0);
  }
  EXPECT_EQ(last_two_before_load, 299);
  ASSERT_GE(first_one_in_load, 300);
  EXPECT_LE(first_one_in_load, 300 + 128 + 2);  // the longest wait, the probe, and the change
  ASSERT_GE(first_two_after, 600);
  EXPECT_LE(first_two_after, 600 + 128 + 2);
  EXPECT_EQ(choice.changes(), 2);
  EXPECT_EQ(choice.threads(), 2);
}

// Within the margin (5%), noise does not move the run: a probe 3% faster changes nothing, one
// 10% faster does.
TEST(ThreadChoice, AProbeMustWinByTheMargin) {
  ThreadChoice close(2, one_second_windows());
  run_windows(close, 200, [](int t, int) { return t == 1 ? 1.03e8 : 1e8; });
  EXPECT_EQ(close.changes(), 0);
  EXPECT_EQ(close.threads(), 2);
  ThreadChoice clear(2, one_second_windows());
  run_windows(clear, 200, [](int t, int) { return t == 1 ? 1.1e8 : 1e8; });
  EXPECT_EQ(clear.changes(), 1);
  EXPECT_EQ(clear.threads(), 1);
}

// Stretches shorter than a window add up to one: the rate is the window's atom-steps over its
// seconds, whatever the stretches were, and the count holds within a window.
TEST(ThreadChoice, ShortStretchesAddUpToAWindow) {
  ThreadChoice choice(2, one_second_windows());
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(choice.threads(), 2);
    choice.record(k == 0 ? 3e7 : 1e7, 0.25);  // 6e7 atom-steps in one second
  }
  EXPECT_DOUBLE_EQ(choice.last_rate(2), 6e7);
  EXPECT_EQ(choice.threads(), 1);  // the first probe
  choice.record(2e7, 0.5);
  EXPECT_EQ(choice.threads(), 1) << "half a window";
  choice.record(2e7, 0.5);
  EXPECT_DOUBLE_EQ(choice.last_rate(1), 4e7);
  EXPECT_EQ(choice.threads(), 2) << "the probe lost";
}

// On more cores the counts are the most, halved down to one, and the choice moves between
// neighbours. With half of eight cores busy, four threads run fastest: from eight it moves to
// four at its first probe, then finds two and eight slower and stays. When the load goes, it
// climbs back to eight.
TEST(ThreadChoice, OnMoreCoresItClimbsToTheBestCount) {
  ThreadChoice choice(8, one_second_windows());
  EXPECT_EQ(choice.counts(), (std::vector<int>{8, 4, 2, 1}));
  auto half_busy = [](int t, int) { return t == 8 ? 2e8 : t == 4 ? 3e8 : t == 2 ? 1.6e8 : 8e7; };
  run_windows(choice, 300, half_busy);
  EXPECT_EQ(choice.in_use(), 4);
  EXPECT_EQ(choice.changes(), 1);
  EXPECT_GE(choice.probes(), 4) << "both neighbours probed, more than once";
  EXPECT_GT(choice.last_rate(2), 0.0);
  EXPECT_GT(choice.last_rate(8), 0.0);
  EXPECT_EQ(choice.last_rate(1), 0.0) << "never probed: not a neighbour of four";
  EXPECT_EQ(choice.last_rate(3), 0.0) << "not a candidate";
  auto alone = [](int t, int) { return 1e8 * t; };
  run_windows(choice, 300, alone);
  EXPECT_EQ(choice.in_use(), 8);
}

TEST(ThreadChoice, RefusesWhatItCannotChooseFrom) {
  EXPECT_THROW(ThreadChoice(1), std::invalid_argument);
  ThreadChoice::Policy p;
  p.probe_every = 0;
  EXPECT_THROW(ThreadChoice(2, p), std::invalid_argument);
}
