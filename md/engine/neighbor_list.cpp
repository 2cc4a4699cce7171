#include "neighbor_list.hpp"

#include "range_scan.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <omp.h>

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
  fill(p, box);
}

void NeighborList::build_in_place(const Particles& p, const Box& box) {
  bin(p, box);
  fill(p, box);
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

template <class VisitRange>
void NeighborList::for_each_candidate_range(std::size_t i, VisitRange&& visit) const {
  const int per_side = grid_.per_side;
  const int c = static_cast<int>(grid_.cell_of[i]);
  const int cx = c % per_side, cy = (c / per_side) % per_side, cz = c / (per_side * per_side);
  const int reach = per_side >= 3 ? 1 : 0;
  auto wrap = [per_side](int k) { return k < 0 ? k + per_side : k >= per_side ? k - per_side : k; };
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy) {
      const std::size_t row =
          (static_cast<std::size_t>(wrap(cz + dz)) * per_side + wrap(cy + dy)) * per_side;
      // The row's cells in stencil order, as runs of consecutive cells: their particles are
      // contiguous in `order`, so a run is one range (at low density most cells hold less than
      // one particle, and the per-cell overhead was most of the cost).
      int dx = -reach;
      while (dx <= reach) {
        const std::size_t first = row + wrap(cx + dx);
        std::size_t last = first;
        while (dx < reach && row + wrap(cx + dx + 1) == last + 1) ++dx, ++last;
        ++dx;
        visit(grid_.start[first], grid_.start[last + 1]);
      }
    }
}

void NeighborList::fill(const Particles& p, const Box& box) {
  // One scan of the candidates: each thread fills its static block of particles into its own
  // buffer, and the blocks are joined in block order, which is the serial order whatever the
  // thread count (so forces stay bitwise independent of it).
  const std::size_t n = p.size();
  offset_.resize(n + 1);
  offset_[0] = 0;
  bool identity = true;
  for (std::size_t k = 0; k < n && identity; ++k) identity = grid_.order[k] == k;
  const RangeScanInputs in{p.x.data(),
                           p.y.data(),
                           p.z.data(),
                           grid_.order.data(),
                           identity,
                           box,
                           list_range_ * list_range_};
#pragma omp parallel
  {
    const std::size_t threads = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = n * t / threads, hi = n * (t + 1) / threads;
    // This thread's rows, allocated without zeroing: only the pages written count towards the
    // resident memory (a zeroed buffer of 8 per particle cost 18 bytes/particle of peak RSS).
    std::size_t room = (hi - lo) * 8 + 64, used = 0;
    auto local = std::make_unique_for_overwrite<std::int32_t[]>(room);
    for (std::size_t i = lo; i < hi; ++i) {
      for_each_candidate_range(i, [&](std::uint32_t begin, std::uint32_t end) {
        if (used + (end - begin) + 8 > room) {
          room = 2 * room + (end - begin);
          auto bigger = std::make_unique_for_overwrite<std::int32_t[]>(room);
          std::copy_n(local.get(), used, bigger.get());
          local = std::move(bigger);
        }
        used += scan_range(in, i, begin, end, local.get() + used);
      });
      offset_[i + 1] = static_cast<std::uint32_t>(used);  // local for now
    }
#pragma omp barrier
#pragma omp single
    {
      block_end_.assign(threads + 1, 0);
      for (std::size_t k = 0; k < threads; ++k) {
        const std::size_t end_of_k = n * (k + 1) / threads, start_of_k = n * k / threads;
        block_end_[k + 1] = block_end_[k] + (end_of_k > start_of_k ? offset_[end_of_k] : 0);
      }
      list_.resize(block_end_[threads]);
    }
    const std::uint32_t base = block_end_[t];
    for (std::size_t i = lo; i < hi; ++i) offset_[i + 1] += base;
    std::copy_n(local.get(), used, list_.begin() + base);
  }
  x0_ = p.x;
  y0_ = p.y;
  z0_ = p.z;
  ++builds_;
}

}  // namespace granular::md
