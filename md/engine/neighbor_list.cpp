#include "neighbor_list.hpp"

#include "free_memory.hpp"
#include "range_scan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <omp.h>

namespace granular::md {

void require_list_offsets_fit(std::size_t entries) {
  constexpr std::size_t kMost = std::numeric_limits<std::uint32_t>::max();
  if (entries > kMost)
    throw std::invalid_argument("the neighbour list would hold " + std::to_string(entries) +
                                " pairs, more than its 32-bit offsets address (" +
                                std::to_string(kMost) +
                                "): use fewer [system] particles, or a smaller R2 + [run] skin");
}

NeighborList::NeighborList(double interaction_range, double skin)
    : interaction_range_(interaction_range), skin_(skin), list_range_(interaction_range + skin) {}

void NeighborList::set_skin(double skin) {
  if (skin == skin_) return;
  // The blocks' sizes at the last fill, scaled by the volume within the range, size the next
  // fill's regions: sampling the rows again (sampled_need) cost a quarter of the adaptive skin's
  // overhead on two threads. A region that the scale underestimates by more than its spare goes
  // on in a buffer of its own (fill).
  const double range = interaction_range_ + skin, grown = range / list_range_;
  if (grown > 1.0)
    for (std::size_t& entries : last_block_)
      entries =
          static_cast<std::size_t>(std::ceil(static_cast<double>(entries) * grown * grown * grown));
  skin_ = skin;
  list_range_ = range;
}

void NeighborList::assign_cells(const Particles& p) {
  const std::size_t n = p.size();
  const int per_side = grid_.per_side;
  const double inv_width = grid_.inv_width;
  auto cell_index = [per_side, inv_width](double c) {
    return std::min(per_side - 1, static_cast<int>(c * inv_width));
  };
  std::int32_t* __restrict cell_of = grid_.cell_of.data();
#pragma omp parallel for schedule(static) if (n >= kParallelPassFrom)
  for (std::size_t i = 0; i < n; ++i)
    cell_of[i] =
        (cell_index(p.z[i]) * per_side + cell_index(p.y[i])) * per_side + cell_index(p.x[i]);
}

void NeighborList::bin(const Particles& p, const Box& box) {
  const std::size_t n = p.size();
  // Fewer than three cells per side would make the 27-cell stencil visit a cell twice.
  int per_side = static_cast<int>(std::floor(box.L / list_range_));
  if (per_side < 3) per_side = 1;
  grid_.per_side = per_side;
  grid_.inv_width = per_side / box.L;
  const std::size_t cells = static_cast<std::size_t>(per_side) * per_side * per_side;
  grid_.cell_of.resize(n);
  const std::size_t had_room_for = grid_.start.capacity();
  grid_.start.assign(cells + 1, 0);
  if (grid_.start.capacity() != had_room_for) return_free_memory();  // a skin that shrank the cells
  assign_cells(p);
  const std::int32_t* cell_of = grid_.cell_of.data();
  std::uint32_t* start = grid_.start.data();
  for (std::size_t i = 0; i < n; ++i) ++start[cell_of[i] + 1];
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  grid_.order.resize(n);
  grid_.order_is_identity = false;
  // The counting sort's cursors are the starts themselves, each advanced to its cell's end and
  // then shifted back by one cell (a copy of them had been 3.4 bytes a particle of the peak).
  for (std::size_t i = 0; i < n; ++i)
    grid_.order[start[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  for (std::size_t c = cells; c > 0; --c) start[c] = start[c - 1];
  start[0] = 0;
}

void NeighborList::rebuild(Particles& p, const Box& box) {
  // The drift leaves the positions unwrapped between builds (within half the skin of the box):
  // they are wrapped here, and the images they cross are counted.
  const std::size_t n = p.size();
  // Raw restrict pointers and Box::wrap_step's selects without branches: as a scalar loop it
  // was a tenth of a build at phi = 0.10 (N = 32000, one thread: 0.20 ms of 3.0).
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict z = p.z.data();
  std::int32_t* __restrict ix = p.ix.data();
  std::int32_t* __restrict iy = p.iy.data();
  std::int32_t* __restrict iz = p.iz.data();
#pragma omp parallel for simd schedule(static) if (n >= kParallelPassFrom)
  for (std::size_t i = 0; i < n; ++i) {
    ix[i] += box.wrap_step(x[i]);
    iy[i] += box.wrap_step(y[i]);
    iz[i] += box.wrap_step(z[i]);
  }
  bin(p, box);
  // The counting sort by cell: now particle k lives in cell order. The forces, computed anew
  // after a build, come back zero; the cells' memory is the images' and tags' scratch, and the
  // cells are then computed again from the sorted positions (a loop over the starts' ranges,
  // 2.7 cells a particle at phi = 0.10, each range's length a branch, had cost five times the
  // gather it replaced, 1.5% of a run's samples at N = 32000). The order is then the identity,
  // which the fill is told instead of reading; its memory is kept for the next build.
  p.reorder_discarding_forces(grid_.order, grid_.cell_of);
  assign_cells(p);
  grid_.order_is_identity = true;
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

// A cell coordinate one step outside [0, side) brought back across the periodic boundary.
static int periodic_cell(int k, int side) {
  return k < 0 ? k + side : k >= side ? k - side : k;
}

template <class VisitRange>
void NeighborList::for_each_candidate_range(std::uint32_t cell, bool skip_earlier,
                                            VisitRange&& visit) const {
  const int per_side = grid_.per_side;
  const int c = static_cast<int>(cell);
  const int cx = c % per_side, cy = (c / per_side) % per_side, cz = c / (per_side * per_side);
  const int reach = per_side >= 3 ? 1 : 0;
  auto wrap = [per_side](int k) { return periodic_cell(k, per_side); };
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
        if (!skip_earlier || last >= cell) visit(grid_.start[first], grid_.start[last + 1]);
      }
    }
}

// What a thread's scan keeps from one particle to the next: the candidate runs of the last
// cell (shared by the cell's particles), and the stencil's rows of cells for the last row of
// cells: its first cell and, in stencil order, the first cell of each neighbouring row that is
// not wholly before it.
struct NeighborList::ScanState {
  CandidateRuns runs;
  std::uint32_t runs_cell = ~0u;
  std::uint32_t row_first = ~0u;
  std::array<std::uint32_t, 9> rows{};
  int row_count = 0;
};

void NeighborList::find_candidate_runs(std::uint32_t cell, bool identity, ScanState& s) const {
  if (cell == s.runs_cell) return;  // the runs of the last particle's cell
  s.runs_cell = cell;
  CandidateRuns& runs = s.runs;
  runs.clear();
  auto add = [&runs](std::uint32_t begin, std::uint32_t end) { runs.add(begin, end); };
  const auto per_side = static_cast<std::uint32_t>(grid_.per_side);
  // Out of cell order, any run may hold a later particle.
  if (!identity || per_side < 3) return for_each_candidate_range(cell, identity, add);
  if (s.row_first == ~0u || cell - s.row_first >= per_side) {  // a new row: its stencil rows
    s.row_first = cell - cell % per_side;
    const auto row = static_cast<int>(cell / per_side), side = static_cast<int>(per_side);
    const int cy = row % side, cz = row / side;
    auto wrap = [side](int k) { return periodic_cell(k, side); };
    s.row_count = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy) {
        const auto first =
            static_cast<std::uint32_t>((wrap(cz + dz) * side + wrap(cy + dy)) * side);
        if (first >= s.row_first) s.rows[s.row_count++] = first;  // the rest precede the row
      }
  }
  const std::uint32_t cx = cell - s.row_first;
  const std::uint32_t* start = grid_.start.data();
  // The rows before this one, half of the stencil, hold only earlier particles: in cell order
  // no later one. Inside the row each stencil row's three cells are one run.
  if (cx > 0 && cx + 1 < per_side) {
    for (int r = 0; r < s.row_count; ++r)
      runs.add(start[s.rows[r] + cx - 1], start[s.rows[r] + cx + 2]);
    return;
  }
  // At the row's ends the three cells wrap around, as two runs in the stencil's order (that of
  // for_each_candidate_range, which took ten times as long a row, 4% to 6% of a build at phi =
  // 0.10): at the start, the last cell, then the first two; at the end, the last two, then the
  // first, which in this cell's own row holds only earlier particles.
  for (int r = 0; r < s.row_count; ++r) {
    const std::uint32_t row = s.rows[r];
    if (cx == 0) {
      runs.add(start[row + per_side - 1], start[row + per_side]);
      runs.add(start[row], start[row + 2]);
    } else {
      runs.add(start[row + per_side - 2], start[row + per_side]);
      if (row != s.row_first) runs.add(start[row], start[row + 1]);
    }
  }
}

std::size_t NeighborList::sampled_need(const RangeScanInputs& in, std::size_t lo,
                                       std::size_t hi) const {
  constexpr std::size_t kStride = 16;
  ScanState state;
  std::vector<std::int32_t> scratch;
  std::size_t found = 0, sampled = 0;
  for (std::size_t i = lo; i < hi; i += kStride, ++sampled) {
    find_candidate_runs(static_cast<std::uint32_t>(grid_.cell_of[i]), in.order_is_identity, state);
    if (scratch.size() < state.runs.candidates + 8) scratch.resize(state.runs.candidates + 8);
    found += scan_runs(in, i, state.runs, scratch.data());
  }
  return sampled == 0 ? 0 : (hi - lo) * found / sampled;
}

void NeighborList::divide_into_slabs(std::size_t n, bool cell_order) {
  const std::size_t layers = static_cast<std::size_t>(grid_.per_side);
  if (!cell_order || layers < 3) {
    slab_first_ = {0, n};
    return;
  }
  // As many slabs as layers, less the remainder modulo three; each at least one layer thick, so
  // a row's partners (its layer and the next) lie in its slab or the next one.
  const std::size_t slabs = 3 * (layers / 3), layer_cells = layers * layers;
  slab_first_.resize(slabs + 1);
  for (std::size_t s = 0; s <= slabs; ++s)
    slab_first_[s] = grid_.start[s * layers / slabs * layer_cells];
}

void NeighborList::reserve_discarding(std::size_t entries) {
  // Freed before the new allocation, so that the two never coexist; a list that has shrunk to
  // less than half (a lattice start has melted) gives the memory back.
  if (entries > capacity_ || 2 * entries < capacity_) {
    list_.reset();
    return_free_memory();  // free_memory.hpp
    list_.reset(static_cast<std::int32_t*>(std::malloc(entries * sizeof(std::int32_t))));
    if (!list_) throw std::bad_alloc();
    capacity_ = entries;
  }
}

void NeighborList::grow_keeping(std::size_t entries) {
  // realloc: where the block is a mapping of its own, or free heap follows it, it grows in place
  // or moves by its page tables; otherwise it is copied, the only case in which two lists are
  // resident at once (the fill trims the old one's pages afterwards).
  void* grown = std::realloc(list_.get(), entries * sizeof(std::int32_t));
  if (!grown) throw std::bad_alloc();
  (void)list_.release();
  list_.reset(static_cast<std::int32_t*>(grown));
  capacity_ = entries;
}

// Each block's region holds the block's head, and a block that outgrew its region has the rest,
// its tail, in `tails`. The heads are moved to their places in an order in which none overwrites
// a head still to move (blocks moving down in ascending order, then blocks moving up in
// descending order), and then the tails after them.
static void join_overflowed_blocks(std::int32_t* list, const std::vector<std::size_t>& region,
                                   const std::vector<std::size_t>& used,
                                   const std::vector<std::size_t>& block_end,
                                   const std::vector<std::vector<std::int32_t>>& tails) {
  const std::size_t blocks = used.size();
  auto head = [&](std::size_t k) { return used[k] - tails[k].size(); };
  auto move_head = [&](std::size_t k) {
    std::memmove(list + block_end[k], list + region[k], head(k) * sizeof(std::int32_t));
  };
  for (std::size_t k = 0; k < blocks; ++k)
    if (block_end[k] <= region[k]) move_head(k);
  for (std::size_t k = blocks; k-- > 0;)
    if (block_end[k] > region[k]) move_head(k);
  for (std::size_t k = 0; k < blocks; ++k)
    std::copy(tails[k].begin(), tails[k].end(), list + block_end[k] + head(k));
}

void NeighborList::fill(const Particles& p, const Box& box) {
  // One scan of the candidates: each thread fills its static block of rows into its own region
  // of one allocation, and the blocks are then moved together in block order, which is the
  // serial order whatever the thread count (so forces stay bitwise independent of it). A
  // region's room is its block's size at the last fill, or at the first fill a sample of its
  // rows, with 2% to spare; a block that outgrows it continues in a buffer of its own, its
  // tail, which the join copies after the blocks (the list realloc'd where the total outgrew it;
  // a tenth of the builds of a fluid that is still heating or cooling). The peak memory of a
  // fill is then about the list itself and the tails: with a buffer per thread joined into a
  // fresh list it had been three times that, at a lattice start 110 bytes/particle.
  const std::size_t n = p.size();
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  const bool known = last_block_.size() == threads && offset_.size() == n + 1;
  offset_.resize(n + 1);
  offset_[0] = 0;
  bool identity = true;  // also where an unsorted build finds the order already sorted
  if (!grid_.order_is_identity)
    for (std::size_t k = 0; k < n && identity; ++k) identity = grid_.order[k] == k;
  const RangeScanInputs in{p.x.data(),
                           p.y.data(),
                           p.z.data(),
                           grid_.order.data(),
                           identity,
                           box,
                           list_range_ * list_range_,
                           n};
  std::vector<std::size_t> region(threads + 1, 0), used(threads, 0), block_end(threads + 1, 0);
  std::vector<std::vector<std::int32_t>> tails(threads);
  bool overflowed = false;
  const int team = static_cast<int>(threads);  // the blocks above are sized for this team
  auto room_for = [](std::size_t need) { return need + need / 50 + 1024; };
#pragma omp parallel num_threads(team)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = n * t / threads, hi = n * (t + 1) / threads;
    const std::size_t need = known ? last_block_[t] : sampled_need(in, lo, hi);
    region[t + 1] = room_for(need);
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t k = 0; k < threads; ++k) region[k + 1] += region[k];
      reserve_discarding(region[threads]);
    }
    std::int32_t* const head = list_.get() + region[t];
    const std::size_t room = region[t + 1] - region[t];
    std::size_t done = 0, head_size = 0;  // head_size: the entries before the tail
    bool spilled = false;
    std::vector<std::int32_t>& tail = tails[t];
    ScanState state;
    for (std::size_t i = lo; i < hi; ++i) {
      find_candidate_runs(static_cast<std::uint32_t>(grid_.cell_of[i]), identity, state);
      const std::size_t most = state.runs.candidates + 8;  // the scan writes up to 8 beyond
      if (!spilled && done + most > room) spilled = true, head_size = done;
      std::int32_t* out = head + done;
      if (spilled) {  // every row from here on, even one short enough for the room left
        const std::size_t in_tail = done - head_size;
        if (tail.size() < in_tail + most) tail.resize(std::max(2 * tail.size(), in_tail + most));
        out = tail.data() + in_tail;
      }
      done += scan_runs(in, i, state.runs, out);
      offset_[i + 1] = static_cast<std::uint32_t>(done);  // local for now
    }
    used[t] = done;
    if (spilled) tail.resize(done - head_size);  // only the entries written
#pragma omp barrier
#pragma omp single
    {
      std::size_t next_need = 0;
      for (std::size_t k = 0; k < threads; ++k) {
        block_end[k + 1] = block_end[k] + used[k];
        overflowed = overflowed || !tails[k].empty();
        next_need += room_for(used[k]);
      }
      if (overflowed) {  // grown to what the next build's regions will ask
        if (block_end[threads] > capacity_) grow_keeping(next_need);
        join_overflowed_blocks(list_.get(), region, used, block_end, tails);
      }
    }
    // Each block moved by its own thread (its rows stay in its cache for the force loop), in
    // block order: a block's destination may overlap the region of the block before, never of
    // the blocks after.
#pragma omp for ordered schedule(static, 1)
    for (std::size_t k = 0; k < threads; ++k) {
#pragma omp ordered
      if (!overflowed && k > 0)
        std::memmove(list_.get() + block_end[k], list_.get() + region[k],
                     used[k] * sizeof(std::int32_t));
    }
    for (std::size_t i = lo; i < hi; ++i)
      offset_[i + 1] += static_cast<std::uint32_t>(block_end[t]);
  }
  if (overflowed) {  // the tails', and the old list's where the list grew elsewhere
    tails = {};
    return_free_memory();
  }
  require_list_offsets_fit(block_end[threads]);  // before a wrapped offset is read
  size_ = block_end[threads];
  last_block_ = used;
  divide_into_slabs(n, identity);
  x0_ = p.x;
  y0_ = p.y;
  z0_ = p.z;
  ++builds_;
}

}  // namespace granular::md
