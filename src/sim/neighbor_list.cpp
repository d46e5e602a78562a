#include "sim/neighbor_list.h"

#include "sim/parallel.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/kernels.h"
#include "sim/simd.h"

namespace floc {

// Entries past the end of the arrays that the cell scan reads (it copies 8 at a time).
constexpr int kReadPast = 8;

double mean_within_reach(int agents, double box, double reach) {
  const double pi = 3.14159265358979323846;
  const double ratio = std::min(1.0, reach / box);
  return agents * 4.0 / 3.0 * pi * ratio * ratio * ratio;
}

void NeighborList::configure(int agents, double box, double cutoff, double skin) {
  agents_ = agents;
  box_ = box;
  skin_ = skin;
  reach_ = cutoff + skin;
  // Cells of side >= reach: an agent's partners lie in its own or the 26 adjacent cells.
  cells_per_side_ = std::max(1, static_cast<int>(std::floor(std::min(box / reach_, 1e6))));
  // Cap the grid so tiny cutoffs in huge boxes do not allocate billions of empty cells.
  const int max_side = std::max(1, static_cast<int>(std::cbrt(8.0 * agents)) + 1);
  cells_per_side_ = std::min(cells_per_side_, std::max(max_side, 3));
  const int side = cells_per_side_;
  const int cells = side * side * side;

  // With fewer than 3 cells per side the 27 offsets wrap onto the same cell more than
  // once; keep each distinct cell once so every pair is found exactly once.
  stencil_ = std::min(27, cells);
  neighbor_cells_.assign(static_cast<std::size_t>(cells) * static_cast<std::size_t>(stencil_), 0);
  for (int cz = 0; cz < side; ++cz)
    for (int cy = 0; cy < side; ++cy)
      for (int cx = 0; cx < side; ++cx) {
        const int cell = (cz * side + cy) * side + cx;
        int* out = neighbor_cells_.data() +
                   static_cast<std::size_t>(cell) * static_cast<std::size_t>(stencil_);
        int n = 0;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = (cx + dx + side) % side, ny = (cy + dy + side) % side,
                        nz = (cz + dz + side) % side;
              const int other = (nz * side + ny) * side + nx;
              if (std::find(out, out + n, other) == out + n) out[n++] = other;
            }
        if (n != stencil_) throw std::logic_error("neighbor_list: inconsistent stencil");
      }
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  cell_of_.assign(static_cast<std::size_t>(agents), 0);
  cell_agents_.assign(static_cast<std::size_t>(agents + kReadPast), 0);
  row_count_.assign(static_cast<std::size_t>(agents), 0);
  // A first guess of the row length: the mean count in a sphere of radius reach, doubled.
  capacity_ = static_cast<int>(
      std::min(static_cast<double>(agents), mean_within_reach(agents, box, reach_) + 16));
  rows_.assign(static_cast<std::size_t>(agents) * static_cast<std::size_t>(capacity_ + kSpill), 0);
}

namespace {

// A stable counting sort of the indices 0 .. count - 1 by key[i] in [0, buckets): start
// (buckets + 1 entries) gets where each bucket begins, out[start[b] ..] the indices with key b
// in increasing order. `fill` is scratch.
void counting_sort(const int* key, int count, int buckets, std::vector<int>& start,
                   std::vector<int>& fill, int* out) {
  start.assign(static_cast<std::size_t>(buckets) + 1, 0);
  for (int i = 0; i < count; ++i) ++start[static_cast<std::size_t>(key[i]) + 1];
  for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  fill.assign(start.begin(), start.end() - 1);
  for (int i = 0; i < count; ++i) out[fill[static_cast<std::size_t>(key[i])]++] = i;
}

}  // namespace

void NeighborList::bin(const Vec3Array& p) {
  const int side = cells_per_side_;
  const double scale = side / box_;
  for (int i = 0; i < agents_; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const int cx = std::min(side - 1, static_cast<int>(p.x[idx] * scale));
    const int cy = std::min(side - 1, static_cast<int>(p.y[idx] * scale));
    const int cz = std::min(side - 1, static_cast<int>(p.z[idx] * scale));
    cell_of_[idx] = (cz * side + cy) * side + cx;
  }
  counting_sort(cell_of_.data(), agents_, side * side * side, cell_start_, sort_fill_,
                cell_agents_.data());
}

void NeighborList::relabel_agents_as_slots() {
  for (int s = 0; s < agents_; ++s) cell_agents_[static_cast<std::size_t>(s)] = s;
  identity_order_ = true;
}

void NeighborList::build(const Vec3Array& p, bool threaded) {
  bin(p);
  ++builds_;
  slots_ = threaded;
  identity_order_ = false;
  // Threaded: work in slot space, agents numbered in cell order (slot s is agent
  // cell_agents_[s]), so partners lie close in memory. Either way the positions are copied
  // in cell order, so that a cell's members are contiguous for the candidate loop.
  sorted_.resize(agents_ + kReadPast);
  for (int s = 0; s < agents_; ++s) {
    const auto a = static_cast<std::size_t>(cell_agents_[static_cast<std::size_t>(s)]);
    sorted_.x[static_cast<std::size_t>(s)] = p.x[a];
    sorted_.y[static_cast<std::size_t>(s)] = p.y[a];
    sorted_.z[static_cast<std::size_t>(s)] = p.z[a];
  }
  const int cells = static_cast<int>(cell_start_.size()) - 1;
  int most = 0;  // the most agents in one cell
  for (int c = 0; c < cells; ++c)
    most = std::max(most, cell_start_[static_cast<std::size_t>(c) + 1] -
                              cell_start_[static_cast<std::size_t>(c)]);
  const auto room = static_cast<std::size_t>(stencil_) * static_cast<std::size_t>(most) + kReadPast;
  candidates_.resize(static_cast<std::size_t>(omp_get_max_threads()));
  for (Candidates& c : candidates_) c.resize(room);
  const SimdKernels& kernels = simd_kernels();
  for (;;) {
    // The rows of the agents of one cell (kernels.h, CellScan). The partners of agent (or
    // slot) i are the later agents (j > i) within reach in the cells of its stencil, listed
    // cell by cell in stencil order and, within a cell, in increasing order (the order of
    // the force sums, so it must not depend on how the loop runs). The stencil's members
    // are copied once per cell into one contiguous list of candidates, which each member's
    // row then scans. Returns the longest row (which may exceed the capacity).
    CellScan scan{sorted_.x.data(),
                  sorted_.y.data(),
                  sorted_.z.data(),
                  cell_agents_.data(),
                  cell_start_.data(),
                  neighbor_cells_.data(),
                  stencil_,
                  slots_,
                  box_,
                  reach_ * reach_,
                  capacity_,
                  capacity_ + kSpill,
                  rows_.data(),
                  row_count_.data(),
                  nullptr,
                  nullptr,
                  nullptr,
                  nullptr};
    auto fill_cell = [&](int cell) {
      CellScan mine = scan;
      Candidates& cand = candidates_[static_cast<std::size_t>(omp_get_thread_num())];
      mine.cand_x = cand.x.data();
      mine.cand_y = cand.y.data();
      mine.cand_z = cand.z.data();
      mine.cand_id = cand.id.data();
      return static_cast<double>(kernels.scan_cell(mine, cell));
    };
    const int longest = static_cast<int>(max_over_agents(cells, fill_cell));
    if (longest <= capacity_) break;
    capacity_ = longest + longest / 4 + 4;
    rows_.assign(static_cast<std::size_t>(agents_) * static_cast<std::size_t>(capacity_ + kSpill),
                 0);
  }
  first_pair_.resize(static_cast<std::size_t>(agents_) + 1);
  first_pair_[0] = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(agents_); ++i)
    first_pair_[i + 1] = first_pair_[i] + row_count_[i];
  pair_i_.resize(static_cast<std::size_t>(first_pair_.back()));
  pair_j_.resize(static_cast<std::size_t>(first_pair_.back()));
  for (int i = 0; i < agents_; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const int* row = rows_.data() + idx * static_cast<std::size_t>(capacity_ + kSpill);
    const auto at = static_cast<std::size_t>(first_pair_[idx]);
    std::copy(row, row + row_count_[idx], pair_j_.begin() + static_cast<std::ptrdiff_t>(at));
    std::fill_n(pair_i_.begin() + static_cast<std::ptrdiff_t>(at), row_count_[idx], i);
  }
  // The same pairs by second member: agent j's are incoming()[first_incoming()[j] ..
  // first_incoming()[j + 1]), in pair order (the sort is stable).
  incoming_.resize(pair_j_.size());
  counting_sort(pair_j_.data(), static_cast<int>(pair_j_.size()), agents_, first_incoming_,
                sort_fill_, incoming_.data());
  // In slot space (agents in cell order) a pair reaching more than half the agents ahead
  // wraps around the box; the first agent such pairs reach.
  wrap_from_ = agents_;
  if (slots_)
    for (std::size_t q = 0; q < pair_i_.size(); ++q)
      if (pair_j_[q] - pair_i_[q] > agents_ / 2) wrap_from_ = std::min(wrap_from_, pair_j_[q]);
}

}  // namespace floc
