// Cell-linked-list pair search with the half stencil of thesis §3.2.6 (5 cells in 2D, 14 in 3D:
// each pair is found once). Cells are 2h plus a skin wide; the pair list keeps every pair closer
// than that and is rebuilt only when some particle has moved more than half the skin since the
// last build, so between rebuilds it still holds every pair within the kernel support. The
// traversal order is fixed (cells in index order, particles in index order inside a cell), so
// runs are deterministic; threads each take a block of cells and their lists are joined in cell
// order, so the lists do not depend on the thread count. For the one-sided passes, each soil
// particle also has its own list of the pairs it is in, in pair order (soil pairs first).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstddef>
#include <vector>

namespace shearband::sph {

template <int D>
class NeighbourSearch {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;
  using Pair = std::array<int, 2>;

  void configure(double support, double skin) {
    support_ = support;
    skin_ = skin;
  }
  // Particles [0, soil_count) are soil, the rest walls; wall-wall pairs are not kept. Returns
  // true when the lists were rebuilt.
  bool update(const std::vector<Vec>& position, std::size_t soil_count);
  // Soil-soil pairs (i < j) and soil-wall pairs (soil first).
  const std::vector<Pair>& soil_pairs() const { return soil_pairs_; }
  const std::vector<Pair>& wall_pairs() const { return wall_pairs_; }
  long rebuilds() const { return rebuilds_; }
  // The pairs of soil particle i, in pair order: an entry e >= 0 is soil pair e with i first (or,
  // from soil_pairs().size() on, wall pair e - soil_pairs().size()); e < 0 is soil pair ~e with i
  // second.
  const int* pairs_begin(std::size_t i) const { return entries_.data() + entry_start_[i]; }
  const int* pairs_end(std::size_t i) const { return entries_.data() + entry_start_[i + 1]; }
  // The other particle of each of those entries (soil or wall), in the same order: the pair
  // passes read it here rather than through the pair list, a load fewer on the chain from an
  // entry to the neighbour's fields (4 B an entry).
  const int* others_begin(std::size_t i) const { return others_.data() + entry_start_[i]; }
  // The positions of the last build, and a rebuild from saved ones (checkpoints): the lists
  // then equal those of the saved search, pair for pair and in the same order.
  const std::vector<Vec>& reference() const { return reference_; }
  void restore(const std::vector<Vec>& reference, std::size_t soil_count, long rebuilds) {
    if (!reference.empty()) build(reference, soil_count);
    rebuilds_ = rebuilds;
  }
  // The soil particles in the order of the last build's cells (cells in index order, particles
  // in index order inside a cell): the order in which the pair list visits them. Kept only when
  // asked for (4 B a particle between rebuilds); empty otherwise.
  void keep_cell_order(bool keep) { keep_cell_order_ = keep; }
  const std::vector<int>& cell_order() const { return cell_order_; }

 private:
  void build(const std::vector<Vec>& position, std::size_t soil_count);
  void index_pairs(std::size_t soil_count);
  static void join_blocks(std::vector<std::vector<Pair>>& blocks, std::vector<Pair>& list);

  double support_ = 0.0;
  double skin_ = 0.0;
  long rebuilds_ = 0;
  std::vector<Vec> reference_;
  std::vector<Pair> soil_pairs_, wall_pairs_;
  std::vector<int> entry_start_, entries_, others_;
  std::vector<int> cell_order_;
  bool keep_cell_order_ = false;
  std::vector<std::vector<Pair>> block_soil_pairs_, block_wall_pairs_;  // per thread
};

extern template class NeighbourSearch<2>;
extern template class NeighbourSearch<3>;

}  // namespace shearband::sph
