// A half Verlet list (each pair stored once, in the row of its lower index) built from a cell
// list, with a skin, stored as compressed rows (4 bytes per stored neighbour). The force loop
// applies each pair to both partners (Newton's third law), so it does half the pair work and
// the list takes half the memory of a full list.
// Results stay bitwise independent of the thread count: the particles are stored in cell order,
// and the rows are cut into slabs of whole cell layers along z (slabs(), a count divisible by
// three, fixed by the box alone). A slab's rows write only to their own slab and the next (slab
// 0 also to the last), so the force loop runs the slabs in three phases (slab s in phase s mod 3)
// whose slabs never write to the same particle; every force is then summed in the same order
// whichever thread runs which slab.
// The list is rebuilt when some particle has moved more than half the skin since the last build;
// each rebuild first re-sorts the particles by cell so that neighbours sit close in memory.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "box.hpp"
#include "particles.hpp"

namespace granular::md {

// The list's offsets are 32-bit (half the bytes of size_t in a stream the force loop reads):
// std::invalid_argument, naming the remedies, where a build would hold more entries than they
// address (hundreds of millions of particles at phi = 0.40 and skin 0.15; the scene's particle
// limit alone does not keep a large R2 + skin below it).
void require_list_offsets_fit(std::size_t entries);

class NeighborList {
 public:
  NeighborList(double interaction_range, double skin);

  // Sorts p by cell and builds the list from the current positions. The forces and friction
  // parts, which a build makes stale, come back zero (Particles::reorder_discarding_forces).
  void rebuild(Particles& p, const Box& box);
  // Builds from the current order without sorting (used when restoring a saved list).
  void build_in_place(const Particles& p, const Box& box);
  // Squared displacement beyond which a rebuild is due ((skin/2)^2); the engine fuses this test
  // into its drift loop and calls rebuild() itself.
  double trigger_distance2() const { return 0.25 * skin_ * skin_; }
  double skin() const { return skin_; }
  // The skin of the next build (rebuild, build_in_place or restore), which must follow at once:
  // the trigger distance changes with it (skin_choice.hpp chooses one).
  void set_skin(double skin);
  double reference(int axis, std::size_t i) const {
    return axis == 0 ? x0_[i] : axis == 1 ? y0_[i] : z0_[i];
  }
  // Recreates the list exactly as it was last built, from the positions it was built at
  // (checkpoint restore: same neighbours in the same order, hence bitwise-equal forces).
  void restore(Particles& p, const Box& box, std::vector<double> x0, std::vector<double> y0,
               std::vector<double> z0);
  const std::vector<double>& reference_x() const { return x0_; }
  const std::vector<double>& reference_y() const { return y0_; }
  const std::vector<double>& reference_z() const { return z0_; }

  const std::int32_t* neighbors(std::size_t i) const { return list_.get() + offset_[i]; }
  std::int32_t count(std::size_t i) const {
    return static_cast<std::int32_t>(offset_[i + 1] - offset_[i]);
  }
  // The compressed rows themselves: row i is entries()[offsets()[i] .. offsets()[i + 1]).
  const std::int32_t* entries() const { return list_.get(); }
  const std::uint32_t* offsets() const { return offset_.data(); }
  std::size_t size() const { return size_; }               // entries
  std::size_t rows() const { return offset_.size() - 1; }  // particles at the last build
  // Row boundaries of the slabs: slab s is rows [slabs()[s], slabs()[s + 1]). Their count is a
  // multiple of three, or one (a box of fewer than three cells a side, or a list built from an
  // order that is not the cell order, which only a hand-made state gives: the loop is then serial).
  const std::vector<std::size_t>& slabs() const { return slab_first_; }
  std::int64_t builds() const { return builds_; }
  double list_range() const { return list_range_; }

 private:
  struct CellGrid {
    int per_side = 1;
    double inv_width = 0.0;
    std::vector<std::uint32_t> start;  // prefix offsets into `order`, per_side^3 + 1 entries
    std::vector<std::uint32_t> order;  // particles sorted by cell (unused after a re-sort:)
    bool order_is_identity = false;    // particle k sits at position k
    // Each particle's cell; int32 like the images and tags, whose reordering uses its memory.
    std::vector<std::int32_t> cell_of;
  };
  void assign_cells(const Particles& p);  // each particle's cell, on the grid bin() sized
  void bin(const Particles& p, const Box& box);
  void fill(const Particles& p, const Box& box);  // compressed rows, one scan per thread
  void divide_into_slabs(std::size_t n, bool cell_order);
  // Entries that rows [lo, hi) will need, from a sample of every 16th row.
  std::size_t sampled_need(const struct RangeScanInputs& in, std::size_t lo, std::size_t hi) const;
  // Room for `entries` entries; the old contents are not kept (a fill rewrites them).
  void reserve_discarding(std::size_t entries);
  // Room for `entries` entries, more than now, keeping the contents.
  void grow_keeping(std::size_t entries);
  // Calls visit(begin, end) for each run of candidate positions in `order` around a cell, in
  // the stencil's order; with skip_earlier, not for the runs of cells before it.
  template <class VisitRange>
  void for_each_candidate_range(std::uint32_t cell, bool skip_earlier, VisitRange&& visit) const;
  // The candidate runs of a cell's particles, into the state (neighbor_list.cpp), kept from the
  // last call while the cell is the same.
  struct ScanState;
  void find_candidate_runs(std::uint32_t cell, bool identity, ScanState& s) const;

  double interaction_range_;
  double skin_;
  double list_range_;
  // Neighbours of i at [offset_[i], offset_[i+1]) of one allocation of capacity_ entries, of
  // which size_ are rows; allocated without zeroing (only pages written count as resident).
  struct Free {
    void operator()(std::int32_t* p) const { std::free(p); }
  };
  std::unique_ptr<std::int32_t, Free> list_;  // malloc'd, so that a fill can realloc it
  std::size_t capacity_ = 0, size_ = 0;
  std::vector<std::uint32_t> offset_;    // N * neighbours < 2^32 (N up to ~10^8 at phi = 0.74)
  std::vector<std::size_t> last_block_;  // entries of each thread's block at the last fill
  std::vector<double> x0_, y0_, z0_;
  std::vector<std::size_t> slab_first_;
  CellGrid grid_;
  std::int64_t builds_ = 0;
};

}  // namespace granular::md
