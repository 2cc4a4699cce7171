// A numeric table kept in memory and written whole (atomically) on every flush. Rewriting a few
// thousand rows is cheap, and it means a crash or a resume never leaves duplicated or missing rows:
// the file always equals the table, and the table is part of the checkpoint.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace granular::md {

class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> columns) : columns_(std::move(columns)) {}

  void add_row(std::vector<double> row);
  std::size_t rows() const { return data_.size() / columns_.size(); }
  double at(std::size_t row, std::size_t column) const {
    return data_[row * columns_.size() + column];
  }
  std::string render() const;
  void write(const std::string& path) const;

  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  std::vector<std::string> columns_;
  std::vector<double> data_;
};

// Raw binary helpers for checkpoints (same machine, same build: no endianness games).
template <class T>
void write_pod(std::ostream& out, const T& v);
template <class T>
void read_pod(std::istream& in, T& v);
void write_doubles(std::ostream& out, const std::vector<double>& v);
// A length beyond the bytes left in the stream is a corrupt checkpoint (io::IoError), not an
// allocation that fails.
void read_doubles(std::istream& in, std::vector<double>& v);
// int32 arrays in the same format (a length, then doubles), converted a few thousand at a time:
// a converted copy of a whole array had added 8 bytes a particle to a checkpoint's peak. A value
// read back that is not an int32 is a corrupt checkpoint.
void write_int32s_as_doubles(std::ostream& out, const std::vector<std::int32_t>& v);
void read_int32s_as_doubles(std::istream& in, std::vector<std::int32_t>& v);

}  // namespace granular::md
