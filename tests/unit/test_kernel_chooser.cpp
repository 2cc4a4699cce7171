// The kernel chooser's protocol: alternate for the trials, keep the faster by median, time both
// again every retune period, and never pick a kernel the build lacks.
#include <gtest/gtest.h>

#include "kernel_chooser.hpp"

using granular::md::KernelChooser;

namespace {

// Runs `calls` calls where kernel 'a' takes ta seconds and 'b' tb (one outlier each way in the
// trials, which the median must ignore); returns what each call ran.
std::string run(KernelChooser<char>& c, int calls, double ta, double tb) {
  std::string ran;
  for (int k = 0; k < calls; ++k) {
    const char kernel = c.next();
    ran += kernel;
    const double outlier = k == 2 ? 100.0 : 1.0;  // call 2 runs 'a': one very slow sample
    c.record(kernel == 'a' ? ta * outlier : tb);
  }
  return ran;
}

}  // namespace

TEST(KernelChooser, AlternatesThenKeepsTheFasterByMedian) {
  KernelChooser<char> c('a', 'b', true);
  const std::string ran = run(c, 20, 1.0, 2.0);  // 'a' is faster despite its outlier
  EXPECT_EQ(ran.substr(0, 10), "ababababab");
  EXPECT_EQ(ran.substr(10), std::string(10, 'a'));
  EXPECT_EQ(c.chosen(), 'a');

  KernelChooser<char> d('a', 'b', true);
  EXPECT_EQ(run(d, 20, 2.0, 1.0).substr(10), std::string(10, 'b'));
}

TEST(KernelChooser, TimesBothAgainEachRetunePeriod) {
  KernelChooser<char> c('a', 'b', true);
  run(c, 2000, 2.0, 1.0);  // settles on 'b'
  EXPECT_EQ(c.chosen(), 'b');
  const std::string again = run(c, 20, 1.0, 2.0);  // now 'a' is faster
  EXPECT_EQ(again.substr(0, 10), "ababababab");
  EXPECT_EQ(again.substr(10), std::string(10, 'a'));
}

TEST(KernelChooser, NeverRunsAnUnavailableKernel) {
  KernelChooser<char> c('a', 'b', false);
  EXPECT_EQ(run(c, 30, 2.0, 1.0), std::string(30, 'a'));
  EXPECT_EQ(c.chosen(), 'a');
}
