#include "run_directory.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>

#include <fmt/format.h>

#include "atomic_file.hpp"

namespace granular::md {

namespace fs = std::filesystem;

RunDirectoryState prepare_run_directory(const std::string& dir, const std::string& scene_toml) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw io::IoError(fmt::format("output '{}' exists and is not a directory", dir));
    const std::string scene_path = dir + "/scene.toml";
    if (fs::exists(scene_path)) {
      if (io::read_file(scene_path) != scene_toml)
        throw io::IoError(fmt::format(
            "output directory '{}' holds a run of a different scene (compare its scene.toml); "
            "choose another -o",
            dir));
      return fs::exists(dir + "/summary.json") ? RunDirectoryState::kComplete
                                               : RunDirectoryState::kIncomplete;
    }
    if (!fs::is_empty(dir, ec))
      throw io::IoError(
          fmt::format("output directory '{}' exists, is not empty and is not a run directory (no "
                      "scene.toml); choose another -o",
                      dir));
  } else {
    fs::create_directories(dir, ec);
    if (ec) throw io::IoError(fmt::format("cannot create '{}': {}", dir, ec.message()));
  }
  io::write_file_atomically(dir + "/scene.toml", scene_toml);
  return RunDirectoryState::kFresh;
}

void require_run_directory(const std::string& dir) {
  if (!fs::exists(dir + "/scene.toml"))
    throw io::IoError(fmt::format(
        "'{}' is not a run directory (no scene.toml): name one that granular run wrote", dir));
}

DirectoryLock::DirectoryLock(const std::string& dir) {
  const std::string path = dir + "/.lock";
  // Close-on-exec: a campaign's runs must not inherit, and so keep, the campaign's lock.
  // A directory that cannot hold the lock (read-only, or a file system without flock) goes
  // unlocked: the lock guards against a mistake, and the run's own writes report real errors.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) return;
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK)
      throw io::IoError(fmt::format(
          "'{}' is in use by another granular process (it holds '{}'): wait for it, or stop it "
          "(Ctrl-C or kill -TERM) and resume",
          dir, path));
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace granular::md
