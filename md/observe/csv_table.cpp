#include "csv_table.hpp"

#include <cstdint>
#include <istream>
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

void read_doubles(std::istream& in, std::vector<double>& v) {
  std::uint64_t n = 0;
  read_pod(in, n);
  if (n > (1ull << 34)) throw io::IoError("checkpoint is corrupt (array length)");
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * 8));
  if (!in) throw io::IoError("checkpoint is truncated");
}

void CsvTable::save(std::ostream& out) const {
  write_doubles(out, data_);
}
void CsvTable::load(std::istream& in) {
  read_doubles(in, data_);
}

}  // namespace granular::md
