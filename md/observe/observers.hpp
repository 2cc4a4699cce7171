// Observables. Each is an object built only if the scene's [observe] names it; it samples every
// `interval()` steps (step 0 included) and writes its own file into the run directory.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "csv_table.hpp"
#include "engine.hpp"
#include "scene.hpp"

namespace granular::md {

class Observer {
 public:
  explicit Observer(std::int64_t interval) : interval_(interval) {}
  virtual ~Observer() = default;
  virtual const char* name() const = 0;
  virtual void observe(const Engine& engine) = 0;
  virtual void write(const std::string& run_dir) const = 0;
  virtual void save(std::ostream& out) const = 0;
  virtual void load(std::istream& in) = 0;
  std::int64_t interval() const { return interval_; }
  bool due(std::int64_t step) const { return step % interval_ == 0; }

 private:
  std::int64_t interval_;
};

// Steps per sampling interval: `every` is a multiple of dt up to rounding.
std::int64_t steps_per(double every, double dt);

// The observers the scene names, in a fixed order. `engine` is the production engine at t = 0
// (the MSD takes its reference positions from it).
std::vector<std::unique_ptr<Observer>> make_observers(const scene::Scene& scene,
                                                      const Engine& engine,
                                                      const std::string& run_dir);

}  // namespace granular::md
