// The checkpoint's arrays (csv_table.hpp): int32 arrays written a chunk at a time in the format
// of the double arrays, and lengths or values that no checkpoint written by granular holds
// refused as corrupt (io::IoError, exit 4) rather than tried (an allocation of 2^34 doubles gave
// std::bad_alloc, exit 5, "not enough memory").
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "atomic_file.hpp"
#include "csv_table.hpp"

using namespace granular;

namespace {

std::string bytes_of_doubles(const std::vector<double>& v) {
  std::ostringstream out;
  md::write_doubles(out, v);
  return out.str();
}

}  // namespace

// More values than one chunk, the extremes of int32 among them: the bytes are those of the same
// values written as doubles (the format is unchanged), and they read back exactly.
TEST(CheckpointArrays, Int32sRoundTripInTheDoublesFormat) {
  std::vector<std::int32_t> v;
  for (std::int32_t k = 0; k < 10000; ++k) v.push_back(k % 7 == 0 ? -k : 3 * k);
  v.push_back(std::numeric_limits<std::int32_t>::min());
  v.push_back(std::numeric_limits<std::int32_t>::max());
  std::ostringstream out;
  md::write_int32s_as_doubles(out, v);
  EXPECT_EQ(out.str(), bytes_of_doubles(std::vector<double>(v.begin(), v.end())));
  std::istringstream in(out.str());
  std::vector<std::int32_t> back;
  md::read_int32s_as_doubles(in, back);
  EXPECT_EQ(back, v);
}

// A length of 2^30 values followed by 80 bytes: refused by name, before anything is allocated.
TEST(CheckpointArrays, ALengthBeyondTheBytesLeftIsCorrupt) {
  std::string bytes = bytes_of_doubles(std::vector<double>(10, 1.0));
  const std::uint64_t huge = 1ull << 30;
  bytes.replace(0, 8, reinterpret_cast<const char*>(&huge), 8);
  for (int as_ints = 0; as_ints < 2; ++as_ints) {
    std::istringstream in(bytes);
    try {
      if (as_ints) {
        std::vector<std::int32_t> v;
        md::read_int32s_as_doubles(in, v);
      } else {
        std::vector<double> v;
        md::read_doubles(in, v);
      }
      ADD_FAILURE() << "accepted";
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("1073741824"), std::string::npos) << e.what();
    }
  }
}

// An integer field holding a fraction or a value beyond int32 is corrupt.
TEST(CheckpointArrays, AnIntegerFieldThatIsNoInt32IsCorrupt) {
  for (double bad : {0.5, 3e9, -3e9, std::numeric_limits<double>::quiet_NaN()}) {
    std::istringstream in(bytes_of_doubles({1.0, bad, 2.0}));
    std::vector<std::int32_t> v;
    EXPECT_THROW(md::read_int32s_as_doubles(in, v), io::IoError) << bad;
  }
}
