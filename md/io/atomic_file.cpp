#include "atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <ostream>
#include <sstream>
#include <streambuf>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

namespace granular::io {
namespace {

// Owns a POSIX file descriptor.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  FileDescriptor(FileDescriptor&& other) noexcept : fd_(other.release()) {}
  FileDescriptor& operator=(FileDescriptor&&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw IoError(fmt::format("{} '{}': {}", what, path, std::strerror(errno)));
}

// Writes all of [data, data + size) to fd, or removes the temporary file and throws.
void write_all(int fd, const char* data, std::size_t size, const std::string& tmp) {
  while (size > 0) {
    const ssize_t written = ::write(fd, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      ::unlink(tmp.c_str());
      errno = saved;
      fail("cannot write (disk full?)", tmp);
    }
    data += written;
    size -= static_cast<std::size_t>(written);
  }
}

// An output buffer over the temporary file's descriptor, for writers that stream.
class DescriptorBuffer : public std::streambuf {
 public:
  DescriptorBuffer(int fd, const std::string& tmp) : fd_(fd), tmp_(tmp), buffer_(1 << 20) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }

 protected:
  int_type overflow(int_type c) override {
    drain();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* data, std::streamsize n) override {
    if (n < epptr() - pptr()) {
      std::memcpy(pptr(), data, static_cast<std::size_t>(n));
      pbump(static_cast<int>(n));
    } else {  // a whole array: past the buffer, straight to the file
      drain();
      write_all(fd_, data, static_cast<std::size_t>(n), tmp_);
    }
    return n;
  }
  int sync() override {
    drain();
    return 0;
  }

 private:
  void drain() {
    write_all(fd_, pbase(), static_cast<std::size_t>(pptr() - pbase()), tmp_);
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  int fd_;
  const std::string& tmp_;
  std::vector<char> buffer_;
};

FileDescriptor create_temporary(const std::string& tmp) {
  FileDescriptor fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) fail("cannot create", tmp);
  return fd;
}

void commit(FileDescriptor fd, const std::string& tmp, const std::string& path) {
  if (::fsync(fd.get()) != 0) fail("cannot flush", tmp);
  if (::close(fd.release()) != 0) fail("cannot close", tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename onto", path);
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view content) {
  const std::string tmp = path + ".tmp";
  FileDescriptor fd = create_temporary(tmp);
  write_all(fd.get(), content.data(), content.size(), tmp);
  commit(std::move(fd), tmp, path);
}

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp";
  FileDescriptor fd = create_temporary(tmp);
  try {
    DescriptorBuffer buffer(fd.get(), tmp);
    std::ostream out(&buffer);
    out.exceptions(std::ios::badbit);  // the buffer's IoError reaches the caller
    write(out);
    out.flush();
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  commit(std::move(fd), tmp, path);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("cannot read '{}'", path));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace granular::io
