#include "observers.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>

#include <fmt/format.h>

#include "atomic_file.hpp"
#include "free_memory.hpp"
#include "reduction.hpp"
#include "sonine.hpp"
#include "xyz.hpp"

namespace granular::md {
namespace {

// Mean velocity, for temperatures relative to the mean (THEORY.md, section 2).
std::array<double, 3> mean_velocity(const Particles& p) {
  const auto s = deterministic_sum<3>(p.size(), [&](std::size_t i, std::array<double, 3>& a) {
    a[0] += p.vx[i], a[1] += p.vy[i], a[2] += p.vz[i];
  });
  const double inv = 1.0 / static_cast<double>(p.size());
  return {s[0] * inv, s[1] * inv, s[2] * inv};
}

kinetic::VelocityMoments moments(const Particles& p) {
  const auto V = mean_velocity(p);
  kinetic::VelocityMoments m;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dx = p.vx[i] - V[0], dy = p.vy[i] - V[1], dz = p.vz[i] - V[2];
    m.add(dx * dx + dy * dy + dz * dz);
  }
  return m;
}

// Observers whose whole state is one table.
class TableObserver : public Observer {
 public:
  TableObserver(std::int64_t interval, std::string file, std::vector<std::string> columns)
      : Observer(interval), file_(std::move(file)), table_(std::move(columns)) {}
  void write(const std::string& dir) const override { table_.write(dir + "/" + file_); }
  void save(std::ostream& out) const override { table_.save(out); }
  void load(std::istream& in) override { table_.load(in); }

 protected:
  std::string file_;
  CsvTable table_;
};

// W_friction only where the scene keeps it ([observe] thermo_friction_work): without the books
// there is nothing to write, and a column of NaN would pass for data.
class ThermoObserver final : public TableObserver {
 public:
  ThermoObserver(std::int64_t interval, bool friction_work)
      : TableObserver(interval, "thermo.csv", columns(friction_work)),
        friction_work_(friction_work) {}
  const char* name() const override { return "thermo"; }
  void observe(const Engine& e) override {
    const double T = moments(e.particles()).temperature();
    const double kin = e.kinetic_energy(), pot = e.potential_energy();
    std::vector<double> row{e.time(), T, kin, pot, kin + pot};
    if (friction_work_) row.push_back(e.friction_work());
    row.push_back(e.heating_work());
    table_.add_row(std::move(row));
  }

 private:
  static std::vector<std::string> columns(bool friction_work) {
    std::vector<std::string> names{"t", "T", "E_kin", "E_pot", "E_total"};
    if (friction_work) names.push_back("W_friction");
    names.push_back("W_heating");
    return names;
  }
  bool friction_work_;
};

class SonineObserver final : public TableObserver {
 public:
  explicit SonineObserver(std::int64_t interval)
      : TableObserver(interval, "sonine.csv", {"t", "a2", "a3", "a4", "T"}) {}
  const char* name() const override { return "sonine"; }
  void observe(const Engine& e) override {
    const auto m = moments(e.particles());
    const auto s = m.sonine();
    table_.add_row({e.time(), s.a2, s.a3, s.a4, m.temperature()});
  }
};

class MsdObserver final : public TableObserver {
 public:
  MsdObserver(std::int64_t interval, const Engine& e)
      : TableObserver(interval, "msd.csv", {"t", "msd"}) {
    const Particles& p = e.particles();
    const double L = e.box().L;
    origin_.resize(3 * p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::size_t t = static_cast<std::size_t>(p.tag[i]);
      origin_[3 * t] = p.x[i] + p.ix[i] * L;
      origin_[3 * t + 1] = p.y[i] + p.iy[i] * L;
      origin_[3 * t + 2] = p.z[i] + p.iz[i] * L;
    }
  }
  const char* name() const override { return "msd"; }
  void observe(const Engine& e) override {
    const Particles& p = e.particles();
    const double L = e.box().L;
    const auto s = deterministic_sum<1>(p.size(), [&](std::size_t i, std::array<double, 1>& a) {
      const std::size_t t = static_cast<std::size_t>(p.tag[i]);
      const double dx = p.x[i] + p.ix[i] * L - origin_[3 * t];
      const double dy = p.y[i] + p.iy[i] * L - origin_[3 * t + 1];
      const double dz = p.z[i] + p.iz[i] * L - origin_[3 * t + 2];
      a[0] += dx * dx + dy * dy + dz * dz;
    });
    table_.add_row({e.time(), s[0] / static_cast<double>(p.size())});
  }
  void save(std::ostream& out) const override {
    TableObserver::save(out);
    write_doubles(out, origin_);
  }
  void load(std::istream& in) override {
    TableObserver::load(in);
    read_doubles(in, origin_);
  }

 private:
  std::vector<double> origin_;  // unwrapped positions at t = 0, by tag
};

class TaggedObserver final : public TableObserver {
 public:
  TaggedObserver(std::int64_t interval, int count)
      : TableObserver(interval, "tagged.csv", {"t", "tag", "x", "y", "z", "vx", "vy", "vz"}),
        count_(count) {}
  const char* name() const override { return "tagged"; }
  void observe(const Engine& e) override {
    const Particles& p = e.particles();
    const double L = e.box().L;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.tag[i] < count_)
        table_.add_row({e.time(), static_cast<double>(p.tag[i]), p.x[i] + p.ix[i] * L,
                        p.y[i] + p.iy[i] * L, p.z[i] + p.iz[i] * L, p.vx[i], p.vy[i], p.vz[i]});
  }

 private:
  std::int64_t count_;
};

// Histogram of the Cartesian components of c = v / sqrt(2T) (T of the same snapshot), pooled
// over snapshots from `from` on, against the Maxwell-Boltzmann density exp(-c^2)/sqrt(pi).
class VdfObserver final : public Observer {
 public:
  VdfObserver(std::int64_t interval, const scene::VdfSpec& spec)
      : Observer(interval), spec_(spec), counts_(static_cast<std::size_t>(spec.bins), 0.0) {}
  const char* name() const override { return "vdf"; }
  void observe(const Engine& e) override {
    if (e.time() < spec_.from - 1e-12) return;
    const Particles& p = e.particles();
    const auto V = mean_velocity(p);
    const double scale = 1.0 / std::sqrt(2.0 * moments(p).temperature());
    const double width = 2.0 * spec_.c_max / spec_.bins;
    auto bin = [&](double c) {
      const double k = std::floor((c + spec_.c_max) / width);
      if (k >= 0 && k < spec_.bins) counts_[static_cast<std::size_t>(k)] += 1.0;
      total_ += 1.0;
    };
    for (std::size_t i = 0; i < p.size(); ++i) {
      bin((p.vx[i] - V[0]) * scale);
      bin((p.vy[i] - V[1]) * scale);
      bin((p.vz[i] - V[2]) * scale);
    }
  }
  void write(const std::string& dir) const override {
    CsvTable t({"c", "f", "f_MB", "count"});
    const double width = 2.0 * spec_.c_max / spec_.bins;
    for (int k = 0; k < spec_.bins; ++k) {
      const double c = -spec_.c_max + (k + 0.5) * width;
      const double n = counts_[static_cast<std::size_t>(k)];
      t.add_row({c, total_ > 0 ? n / (total_ * width) : 0.0,
                 std::exp(-c * c) / std::sqrt(std::numbers::pi), n});
    }
    t.write(dir + "/vdf.csv");
  }
  void save(std::ostream& out) const override {
    write_doubles(out, counts_);
    write_pod(out, total_);
  }
  void load(std::istream& in) override {
    read_doubles(in, counts_);
    read_pod(in, total_);
  }

 private:
  scene::VdfSpec spec_;
  std::vector<double> counts_;
  double total_ = 0.0;
};

// Extended-XYZ frames with unwrapped positions, one file per frame (each written atomically;
// OVITO loads the series with the pattern frames/frame_*.xyz).
class TrajectoryObserver final : public Observer {
 public:
  TrajectoryObserver(std::int64_t interval, std::string dir)
      : Observer(interval), dir_(std::move(dir)) {}
  const char* name() const override { return "trajectory"; }
  void observe(const Engine& e) override {
    std::filesystem::create_directories(dir_ + "/frames");
    io::write_file_atomically(
        fmt::format("{}/frames/frame_{:010d}.xyz", dir_, e.step_count()),
        [&e](std::ostream& out) { io::write_xyz(out, e.particles(), e.box(), e.time(), true); });
    return_free_memory();  // the frame's inverse of the tags, and the writer's buffer
  }
  void write(const std::string&) const override {}
  void save(std::ostream&) const override {}
  void load(std::istream&) override {}

 private:
  std::string dir_;
};

}  // namespace

std::int64_t steps_per(double every, double dt) {
  return std::max<std::int64_t>(1, std::llround(every / dt));
}

std::vector<std::unique_ptr<Observer>> make_observers(const scene::Scene& s, const Engine& engine,
                                                      const std::string& run_dir) {
  const scene::ObserveSpec& o = s.observe;
  const double dt = s.run.dt;
  std::vector<std::unique_ptr<Observer>> list;
  if (o.thermo_every)
    list.push_back(
        std::make_unique<ThermoObserver>(steps_per(*o.thermo_every, dt), o.thermo_friction_work));
  if (o.sonine_every)
    list.push_back(std::make_unique<SonineObserver>(steps_per(*o.sonine_every, dt)));
  if (o.vdf) list.push_back(std::make_unique<VdfObserver>(steps_per(o.vdf->every, dt), *o.vdf));
  if (o.msd_every)
    list.push_back(std::make_unique<MsdObserver>(steps_per(*o.msd_every, dt), engine));
  if (o.tagged)
    list.push_back(
        std::make_unique<TaggedObserver>(steps_per(o.tagged->every, dt), o.tagged->count));
  if (o.trajectory)
    list.push_back(
        std::make_unique<TrajectoryObserver>(steps_per(o.trajectory->every, dt), run_dir));
  return list;
}

}  // namespace granular::md
