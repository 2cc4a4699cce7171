#include "neighbor_list.hpp"

#include <algorithm>
#include <cmath>

namespace granular::md {

NeighborList::NeighborList(double interaction_range, double skin)
    : skin_(skin), list_range_(interaction_range + skin) {}

void NeighborList::bin(const Particles& p, const Box& box) {
  const std::size_t n = p.size();
  // Fewer than three cells per side would make the 27-cell stencil visit a cell twice.
  int per_side = static_cast<int>(std::floor(box.L / list_range_));
  if (per_side < 3) per_side = 1;
  grid_.per_side = per_side;
  grid_.inv_width = per_side / box.L;
  const std::size_t cells = static_cast<std::size_t>(per_side) * per_side * per_side;
  grid_.cell_of.resize(n);
  grid_.start.assign(cells + 1, 0);
  auto cell_index = [&](double c) {
    return std::min(per_side - 1, static_cast<int>(c * grid_.inv_width));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = static_cast<std::uint32_t>(
        (cell_index(p.z[i]) * per_side + cell_index(p.y[i])) * per_side + cell_index(p.x[i]));
    grid_.cell_of[i] = c;
    ++grid_.start[c + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) grid_.start[c + 1] += grid_.start[c];
  grid_.order.resize(n);
  std::vector<std::uint32_t> cursor(grid_.start.begin(), grid_.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) grid_.order[cursor[grid_.cell_of[i]]++] = i;
}

void NeighborList::rebuild(Particles& p, const Box& box) {
  bin(p, box);
  p.permute(grid_.order);  // counting sort by cell: now particle k lives in cell order
  for (std::size_t k = 0; k < p.size(); ++k) grid_.order[k] = k;
  std::vector<std::uint32_t> sorted_cells(p.size());
  // After the permutation, cell_of must follow the particles to their new slots.
  for (std::size_t c = 0; c + 1 < grid_.start.size(); ++c)
    for (std::uint32_t k = grid_.start[c]; k < grid_.start[c + 1]; ++k) sorted_cells[k] = c;
  grid_.cell_of.swap(sorted_cells);
  while (!fill(p, box)) stride_ *= 2;
}

void NeighborList::build_in_place(const Particles& p, const Box& box) {
  bin(p, box);
  while (!fill(p, box)) stride_ *= 2;
}

void NeighborList::restore(Particles& p, const Box& box, std::vector<double> x0,
                           std::vector<double> y0, std::vector<double> z0) {
  // The list depends only on the positions at build time; build from those, then put the
  // present positions back.
  p.x.swap(x0), p.y.swap(y0), p.z.swap(z0);
  build_in_place(p, box);
  p.x.swap(x0), p.y.swap(y0), p.z.swap(z0);
  --builds_;  // a restore is not a new build
}

bool NeighborList::fill(const Particles& p, const Box& box) {
  const std::size_t n = p.size();
  list_.resize(n * stride_);
  count_.assign(n, 0);
  const double range2 = list_range_ * list_range_;
  const int per_side = grid_.per_side;
  bool overflow = false;
#pragma omp parallel for schedule(static) reduction(|| : overflow)
  for (std::size_t i = 0; i < n; ++i) {
    const int c = static_cast<int>(grid_.cell_of[i]);
    const int cx = c % per_side, cy = (c / per_side) % per_side, cz = c / (per_side * per_side);
    const int reach = per_side >= 3 ? 1 : 0;
    std::int32_t found = 0;
    std::int32_t* out = &list_[i * stride_];
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const int nx = (cx + dx + per_side) % per_side, ny = (cy + dy + per_side) % per_side,
                    nz = (cz + dz + per_side) % per_side;
          const std::size_t cell = (static_cast<std::size_t>(nz) * per_side + ny) * per_side + nx;
          for (std::uint32_t k = grid_.start[cell]; k < grid_.start[cell + 1]; ++k) {
            const std::uint32_t j = grid_.order[k];
            if (j == i) continue;
            const double ddx = box.minimum_image(p.x[i] - p.x[j]);
            const double ddy = box.minimum_image(p.y[i] - p.y[j]);
            const double ddz = box.minimum_image(p.z[i] - p.z[j]);
            if (ddx * ddx + ddy * ddy + ddz * ddz < range2) {
              if (found < stride_) out[found] = static_cast<std::int32_t>(j);
              ++found;
            }
          }
        }
    count_[i] = found;
    if (found > stride_) overflow = true;
  }
  if (overflow) return false;
  x0_ = p.x;
  y0_ = p.y;
  z0_ = p.z;
  ++builds_;
  return true;
}

bool NeighborList::needs_rebuild(const Particles& p, const Box& box) const {
  if (x0_.size() != p.size()) return true;
  const double limit2 = 0.25 * skin_ * skin_;
  bool moved = false;
#pragma omp parallel for schedule(static) reduction(|| : moved)
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dx = box.minimum_image(p.x[i] - x0_[i]);
    const double dy = box.minimum_image(p.y[i] - y0_[i]);
    const double dz = box.minimum_image(p.z[i] - z0_[i]);
    if (dx * dx + dy * dy + dz * dz > limit2) moved = true;
  }
  return moved;
}

std::size_t NeighborList::total_pairs() const {
  std::size_t total = 0;
  for (auto c : count_) total += static_cast<std::size_t>(c);
  return total / 2;
}

}  // namespace granular::md
