// The run directory contract (what the validator and other tools read):
//   scene.toml     the resolved scene; `granular run scene.toml` reproduces the run
//   thermo.csv     t,T,E_kin,E_pot,E_total,W_friction,W_heating (per particle; W cumulative;
//                  no W_friction where [observe] thermo_friction_work = false)
//   sonine.csv     t,a2,a3,a4,T          vdf.csv   c,f,f_MB,count
//   msd.csv        t,msd                 tagged.csv t,tag,x,y,z,vx,vy,vz (unwrapped)
//   frames/        extended-XYZ frames   checkpoint.bin  the latest checkpoint
//   summary.json   written last: its presence marks a complete run
//   .lock          held (flock) while a process runs in the directory
#pragma once

#include <string>

namespace granular::md {

enum class RunDirectoryState { kFresh, kIncomplete, kComplete };

// Creates `dir` (or accepts an empty one) and writes scene.toml; or recognises a run directory
// of the same scene. Throws io::IoError for anything else, before writing anything.
RunDirectoryState prepare_run_directory(const std::string& dir, const std::string& scene_toml);

// Throws io::IoError unless `dir` holds a run's scene.toml: for the verbs that read a run
// directory (`run --resume`, `validate`), before they read anything else.
void require_run_directory(const std::string& dir);

// An exclusive lock on a directory for as long as this object lives (flock on DIR/.lock, which
// the kernel releases when the process ends, however it ends): a second process that would run
// the same run, or the same campaign, is refused instead of repeating the work beside the first.
// Throws io::IoError naming the directory where another process holds it.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace granular::md
