// The kernel chooser's protocol: alternate for the trials, keep the faster by median, time both
// again every retune period, and never pick a kernel the build lacks.
#include <gtest/gtest.h>

#include "kernel_chooser.hpp"

using granular::md::KernelChooser;
using Chooser = KernelChooser<char>;
constexpr int kTrialCalls = 2 * Chooser::kTrials * Chooser::kBlock;

// The trial phase: blocks of kBlock calls, a first.
std::string trial_pattern() {
  std::string s;
  for (int b = 0; b < 2 * Chooser::kTrials; ++b)
    s += std::string(Chooser::kBlock, b % 2 ? 'b' : 'a');
  return s;
}

namespace {

// Runs `calls` calls where kernel 'a' takes ta seconds and 'b' tb (one outlier each way in the
// trials, which the median must ignore); returns what each call ran.
std::string run(KernelChooser<char>& c, int calls, double ta, double tb) {
  std::string ran;
  for (int k = 0; k < calls; ++k) {
    const char kernel = c.next();
    ran += kernel;
    const double outlier = k == 2 ? 100.0 : 1.0;  // call 2 runs 'a': one very slow block
    c.record(kernel == 'a' ? ta * outlier : tb);
  }
  return ran;
}

}  // namespace

TEST(KernelChooser, AlternatesThenKeepsTheFasterByMedian) {
  Chooser c('a', 'b', true);
  const std::string ran = run(c, kTrialCalls + 10, 1.0, 2.0);  // 'a' faster despite its outlier
  EXPECT_EQ(ran.substr(0, kTrialCalls), trial_pattern());
  EXPECT_EQ(ran.substr(kTrialCalls), std::string(10, 'a'));
  EXPECT_EQ(c.chosen(), 'a');

  Chooser d('a', 'b', true);
  EXPECT_EQ(run(d, kTrialCalls + 10, 2.0, 1.0).substr(kTrialCalls), std::string(10, 'b'));
}

TEST(KernelChooser, TimesBothAgainEachRetunePeriod) {
  Chooser c('a', 'b', true);
  run(c, Chooser::kRetune, 2.0, 1.0);  // settles on 'b'
  EXPECT_EQ(c.chosen(), 'b');
  const std::string again = run(c, kTrialCalls + 10, 1.0, 2.0);  // now 'a' is faster
  EXPECT_EQ(again.substr(0, kTrialCalls), trial_pattern());
  EXPECT_EQ(again.substr(kTrialCalls), std::string(10, 'a'));
}

TEST(KernelChooser, NeverRunsAnUnavailableKernel) {
  Chooser c('a', 'b', false);
  EXPECT_EQ(run(c, 30, 2.0, 1.0), std::string(30, 'a'));
  EXPECT_EQ(c.chosen(), 'a');
}
