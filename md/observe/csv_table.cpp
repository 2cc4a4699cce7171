#include "csv_table.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>

#include <fmt/format.h>

#include "atomic_file.hpp"

namespace granular::md {

void CsvTable::add_row(std::vector<double> row) {
  if (row.size() != columns_.size()) throw std::logic_error("CsvTable: row width mismatch");
  data_.insert(data_.end(), row.begin(), row.end());
}

std::string CsvTable::render() const {
  std::string out;
  for (std::size_t c = 0; c < columns_.size(); ++c) out += (c ? "," : "") + columns_[c];
  out += '\n';
  for (std::size_t r = 0; r < rows(); ++r) {
    for (std::size_t c = 0; c < columns_.size(); ++c)
      out += fmt::format("{}{:.10g}", c ? "," : "", at(r, c));
    out += '\n';
  }
  return out;
}

void CsvTable::write(const std::string& path) const {
  io::write_file_atomically(path, render());
}

template <class T>
void write_pod(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void read_pod(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw io::IoError("checkpoint is truncated");
}
template void write_pod(std::ostream&, const std::int64_t&);
template void write_pod(std::ostream&, const std::uint64_t&);
template void write_pod(std::ostream&, const double&);
template void read_pod(std::istream&, std::int64_t&);
template void read_pod(std::istream&, std::uint64_t&);
template void read_pod(std::istream&, double&);

void write_doubles(std::ostream& out, const std::vector<double>& v) {
  write_pod(out, static_cast<std::uint64_t>(v.size()));
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * 8));
}

// The length of the array that follows, checked against the bytes left where the stream can
// tell them (a file), else against 2^34.
static std::size_t read_array_length(std::istream& in) {
  std::uint64_t n = 0;
  read_pod(in, n);
  const std::istream::pos_type here = in.tellg();
  if (here != std::istream::pos_type(-1)) {
    in.seekg(0, std::ios::end);
    const std::istream::pos_type end = in.tellg();
    in.seekg(here);
    const auto left = static_cast<std::uint64_t>(end - here);
    if (!in || n > left / 8)
      throw io::IoError(fmt::format(
          "checkpoint is corrupt (an array of {} values where {} bytes are left)", n, left));
  }
  if (n > (1ull << 34)) throw io::IoError("checkpoint is corrupt (array length)");
  return static_cast<std::size_t>(n);
}

void read_doubles(std::istream& in, std::vector<double>& v) {
  const std::size_t n = read_array_length(in);
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * 8));
  if (!in) throw io::IoError("checkpoint is truncated");
}

namespace {
constexpr std::size_t kConvertedAtOnce = 4096;
}

void write_int32s_as_doubles(std::ostream& out, const std::vector<std::int32_t>& v) {
  write_pod(out, static_cast<std::uint64_t>(v.size()));
  std::array<double, kConvertedAtOnce> chunk;
  for (std::size_t k = 0; k < v.size(); k += kConvertedAtOnce) {
    const std::size_t m = std::min(kConvertedAtOnce, v.size() - k);
    std::copy_n(v.begin() + static_cast<std::ptrdiff_t>(k), m, chunk.begin());
    out.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(m * 8));
  }
}

void read_int32s_as_doubles(std::istream& in, std::vector<std::int32_t>& v) {
  const std::size_t n = read_array_length(in);
  v.resize(n);
  std::array<double, kConvertedAtOnce> chunk;
  for (std::size_t k = 0; k < n; k += kConvertedAtOnce) {
    const std::size_t m = std::min(kConvertedAtOnce, n - k);
    in.read(reinterpret_cast<char*>(chunk.data()), static_cast<std::streamsize>(m * 8));
    if (!in) throw io::IoError("checkpoint is truncated");
    for (std::size_t q = 0; q < m; ++q) {
      const double d = chunk[q];
      if (!(d >= std::numeric_limits<std::int32_t>::min() &&
            d <= std::numeric_limits<std::int32_t>::max() && d == std::trunc(d)))
        throw io::IoError(fmt::format("checkpoint is corrupt (an integer field holds {})", d));
      v[k + q] = static_cast<std::int32_t>(d);
    }
  }
}

void CsvTable::save(std::ostream& out) const {
  write_doubles(out, data_);
}
void CsvTable::load(std::istream& in) {
  read_doubles(in, data_);
}

}  // namespace granular::md
