// Cell-linked list with the half stencil of thesis §3.2.6 (see neighbours.hpp).
#include "sph/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace shearband::sph {

namespace {
// The half stencil: offsets in {-1,0,1}^D whose last non-zero component is positive, plus the
// cell itself (handled separately). 4 offsets in 2D and 13 in 3D.
template <int D>
std::vector<std::array<int, D>> half_stencil() {
  std::vector<std::array<int, D>> offsets;
  const int total = D == 2 ? 9 : 27;
  for (int code = 0; code < total; ++code) {
    std::array<int, D> offset;
    int rest = code;
    for (int axis = 0; axis < D; ++axis) {
      offset[axis] = rest % 3 - 1;
      rest /= 3;
    }
    int last = 0;
    for (int axis = D - 1; axis >= 0; --axis) {
      if (offset[axis] != 0) {
        last = offset[axis];
        break;
      }
    }
    if (last > 0) offsets.push_back(offset);
  }
  return offsets;
}
}  // namespace

template <int D>
bool NeighbourSearch<D>::update(const std::vector<Vec>& position, std::size_t soil_count) {
  bool rebuild = reference_.size() != position.size();
  if (!rebuild) {
    const double limit = 0.25 * skin_ * skin_;  // (skin / 2)^2
    for (std::size_t i = 0; i < position.size(); ++i) {
      if ((position[i] - reference_[i]).squaredNorm() > limit) {
        rebuild = true;
        break;
      }
    }
  }
  if (rebuild) build(position, soil_count);
  return rebuild;
}

template <int D>
void NeighbourSearch<D>::build(const std::vector<Vec>& position, std::size_t soil_count) {
  ++rebuilds_;
  reference_ = position;
  soil_pairs_.clear();
  wall_pairs_.clear();
  const std::size_t count = position.size();
  if (count == 0) {
    cell_order_.clear();
    index_pairs(soil_count);
    return;
  }
  const double cell = support_ + skin_;
  Vec low = position[0], high = position[0];
  for (const Vec& r : position) {
    low = low.cwiseMin(r);
    high = high.cwiseMax(r);
  }
  std::array<int, D> cells;
  long total = 1;
  for (int axis = 0; axis < D; ++axis) {
    const double extent = (high[axis] - low[axis]) / cell;
    // A particle thrown far away (or a NaN) would make the grid unbounded: that run has failed.
    if (!(extent < 1e6)) {
      throw NumericalError("sph: particles spread over " + std::to_string(extent) +
                           " cells along axis " + std::to_string(axis) +
                           " (a particle left the domain or became NaN); the run is unstable");
    }
    cells[axis] = std::max(1, static_cast<int>(std::floor(extent)) + 1);
    total *= cells[axis];
  }
  if (total > 64 * static_cast<long>(count) + 1000000) {
    throw NumericalError("sph: the cell grid would need " + std::to_string(total) + " cells for " +
                         std::to_string(count) +
                         " particles (a particle left the domain); the run is unstable");
  }
  auto cell_of = [&](const Vec& r, std::array<int, D>& index) {
    long flat = 0, stride = 1;
    for (int axis = 0; axis < D; ++axis) {
      index[axis] = std::min(cells[axis] - 1, static_cast<int>((r[axis] - low[axis]) / cell));
      flat += index[axis] * stride;
      stride *= cells[axis];
    }
    return static_cast<int>(flat);
  };
  // Counting sort of particles by cell, stable in particle index. The cell arrays live only
  // for the build (8 B a particle that a run would otherwise hold between its rare rebuilds).
  std::vector<int> cell_start(total + 1, 0), cell_particles(count);
  {
    std::vector<int> particle_cell(count);
    std::array<int, D> index;
    for (std::size_t i = 0; i < count; ++i) {
      particle_cell[i] = cell_of(position[i], index);
      ++cell_start[particle_cell[i] + 1];
    }
    for (long c = 0; c < total; ++c) cell_start[c + 1] += cell_start[c];
    std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < count; ++i) cell_particles[fill[particle_cell[i]]++] = int(i);
  }
  cell_order_.clear();
  if (keep_cell_order_) {
    cell_order_.reserve(soil_count);
    for (const int i : cell_particles) {
      if (i < static_cast<int>(soil_count)) cell_order_.push_back(i);
    }
  }
  static const auto stencil = half_stencil<D>();
  const double reach2 = cell * cell;
  const int soil = static_cast<int>(soil_count);
#ifdef _OPENMP
  const int blocks = omp_get_max_threads();
#else
  const int blocks = 1;
#endif
  block_soil_pairs_.resize(blocks);
  block_wall_pairs_.resize(blocks);
  // Each block holds a contiguous range of cells; joined in block order, the lists are those of
  // one pass over the cells in index order.
#ifdef _OPENMP
#pragma omp parallel for schedule(static, 1) num_threads(blocks)
#endif
  for (int block = 0; block < blocks; ++block) {
    auto& soil_pairs = block_soil_pairs_[block];
    auto& wall_pairs = block_wall_pairs_[block];
    soil_pairs.clear();
    wall_pairs.clear();
    auto consider = [&](int a, int b) {
      if (a >= soil && b >= soil) return;
      if ((position[a] - position[b]).squaredNorm() >= reach2) return;
      if (a < soil && b < soil) {
        soil_pairs.push_back({std::min(a, b), std::max(a, b)});
      } else {
        wall_pairs.push_back(a < soil ? Pair{a, b} : Pair{b, a});
      }
    };
    const long first_cell = total * block / blocks, last_cell = total * (block + 1) / blocks;
    for (long c = first_cell; c < last_cell; ++c) {
      const int begin = cell_start[c], end = cell_start[c + 1];
      if (begin == end) continue;
      std::array<int, D> here;
      long rest = c;
      for (int axis = 0; axis < D; ++axis) {
        here[axis] = static_cast<int>(rest % cells[axis]);
        rest /= cells[axis];
      }
      for (int p = begin; p < end; ++p) {
        for (int q = p + 1; q < end; ++q) consider(cell_particles[p], cell_particles[q]);
      }
      for (const auto& offset : stencil) {
        long flat = 0, stride = 1;
        bool inside = true;
        for (int axis = 0; axis < D; ++axis) {
          const int k = here[axis] + offset[axis];
          if (k < 0 || k >= cells[axis]) {
            inside = false;
            break;
          }
          flat += k * stride;
          stride *= cells[axis];
        }
        if (!inside) continue;
        const int other_begin = cell_start[flat], other_end = cell_start[flat + 1];
        for (int p = begin; p < end; ++p) {
          for (int q = other_begin; q < other_end; ++q) {
            consider(cell_particles[p], cell_particles[q]);
          }
        }
      }
    }
  }
  join_blocks(block_soil_pairs_, soil_pairs_);
  join_blocks(block_wall_pairs_, wall_pairs_);
  index_pairs(soil_count);
}

template <int D>
void NeighbourSearch<D>::join_blocks(std::vector<std::vector<Pair>>& blocks,
                                     std::vector<Pair>& list) {
  // The list is held at its exact size and the blocks are let go: the lists are the largest
  // arrays of a run, and a rebuild is rare enough that allocating the blocks again costs nothing.
  std::size_t size = 0;
  for (const auto& block : blocks) size += block.size();
  std::vector<Pair> joined;
  joined.reserve(size);
  for (auto& block : blocks) {
    joined.insert(joined.end(), block.begin(), block.end());
    std::vector<Pair>().swap(block);
  }
  list.swap(joined);
}

template <int D>
void NeighbourSearch<D>::index_pairs(std::size_t soil_count) {
  entry_start_.assign(soil_count + 1, 0);
  for (const Pair& pair : soil_pairs_) {
    ++entry_start_[pair[0] + 1];
    ++entry_start_[pair[1] + 1];
  }
  for (const Pair& pair : wall_pairs_) ++entry_start_[pair[0] + 1];
  for (std::size_t i = 0; i < soil_count; ++i) entry_start_[i + 1] += entry_start_[i];
  entries_.resize(entry_start_[soil_count]);
  entries_.shrink_to_fit();
  others_.resize(entries_.size());
  others_.shrink_to_fit();
  std::vector<int> fill(entry_start_.begin(), entry_start_.end() - 1);
  const int soil_pair_count = static_cast<int>(soil_pairs_.size());
  for (int p = 0; p < soil_pair_count; ++p) {
    const int first = soil_pairs_[p][0], second = soil_pairs_[p][1];
    others_[fill[first]] = second;
    entries_[fill[first]++] = p;
    others_[fill[second]] = first;
    entries_[fill[second]++] = ~p;
  }
  for (std::size_t p = 0; p < wall_pairs_.size(); ++p) {
    const int soil = wall_pairs_[p][0];
    others_[fill[soil]] = wall_pairs_[p][1];
    entries_[fill[soil]++] = soil_pair_count + static_cast<int>(p);
  }
}

template class NeighbourSearch<2>;
template class NeighbourSearch<3>;

}  // namespace shearband::sph
