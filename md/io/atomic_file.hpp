// Whole-file writes that are never seen half-done: write "name.tmp", fsync, rename over "name".
// A crash leaves either the old file or the new one.
#pragma once

#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>

namespace granular::io {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void write_file_atomically(const std::string& path, std::string_view content);
// The same for a writer that streams its content (a checkpoint: its arrays go to the file as they
// are, without a copy of the whole file in memory). If `write` throws, the temporary file is
// removed and the old file stays.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);
std::string read_file(const std::string& path);

}  // namespace granular::io
