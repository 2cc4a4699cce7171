// Whole-file writes that are never seen half-done: write "name.tmp", fsync, rename over "name".
// A crash leaves either the old file or the new one.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace granular::io {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void write_file_atomically(const std::string& path, std::string_view content);
std::string read_file(const std::string& path);

}  // namespace granular::io
