#include "sim/neighbor_list.h"

#include "sim/parallel.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#if defined(__AVX512F__)
#if !defined(__clang__)  // see pair_kernel.cpp
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#endif

namespace floc {
namespace {

// minimum_image() without branches: the same value (d - L, d + L or d, each exact), as a
// select, for loops where the wrap is frequent and unpredictable.
inline double minimum_image_select(double d, double box, double half_box) {
  const double up = d < -half_box ? box : 0.0, down = d > half_box ? box : 0.0;
  return (d - down) + up;
}

}  // namespace

void NeighborList::configure(int agents, double box, double cutoff, double skin) {
  agents_ = agents;
  box_ = box;
  skin_ = skin;
  reach_ = cutoff + skin;
  // Cells of side >= reach: an agent's partners lie in its own or the 26 adjacent cells.
  cells_per_side_ = std::max(1, static_cast<int>(std::floor(box / reach_)));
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
  cell_agents_.assign(static_cast<std::size_t>(agents), 0);
  row_count_.assign(static_cast<std::size_t>(agents), 0);
  // A first guess of the row length: the mean count in a sphere of radius reach, doubled.
  const double pi = 3.14159265358979323846;
  const double mean = agents * 4.0 / 3.0 * pi * reach_ * reach_ * reach_ / (box * box * box);
  capacity_ = std::min(agents, static_cast<int>(mean) + 16);
  rows_.assign(static_cast<std::size_t>(agents) * static_cast<std::size_t>(capacity_ + kSpill), 0);
}

void NeighborList::bin(const Vec3Array& p) {
  const int side = cells_per_side_;
  const double scale = side / box_;
  std::fill(cell_start_.begin(), cell_start_.end(), 0);
  for (int i = 0; i < agents_; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const int cx = std::min(side - 1, static_cast<int>(p.x[idx] * scale));
    const int cy = std::min(side - 1, static_cast<int>(p.y[idx] * scale));
    const int cz = std::min(side - 1, static_cast<int>(p.z[idx] * scale));
    const int cell = (cz * side + cy) * side + cx;
    cell_of_[idx] = cell;
    ++cell_start_[static_cast<std::size_t>(cell) + 1];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < agents_; ++i)
    cell_agents_[static_cast<std::size_t>(
        fill[static_cast<std::size_t>(cell_of_[static_cast<std::size_t>(i)])]++)] = i;
}

void NeighborList::build_incident() const {
  // Counting sort of the pair ends by agent, visiting pairs in order: each agent's list is
  // in increasing pair order, the order in which the serial scatter adds them.
  first_incident_.assign(static_cast<std::size_t>(agents_) + 1, 0);
  for (std::size_t q = 0; q < pair_i_.size(); ++q) {
    ++first_incident_[static_cast<std::size_t>(pair_i_[q]) + 1];
    ++first_incident_[static_cast<std::size_t>(pair_j_[q]) + 1];
  }
  for (std::size_t k = 1; k < first_incident_.size(); ++k)
    first_incident_[k] += first_incident_[k - 1];
  incident_.resize(2 * pair_i_.size());
  std::vector<int> fill(first_incident_.begin(), first_incident_.end() - 1);
  for (std::size_t q = 0; q < pair_i_.size(); ++q) {
    const int code = 2 * static_cast<int>(q);
    incident_[static_cast<std::size_t>(fill[static_cast<std::size_t>(pair_i_[q])]++)] = code;
    incident_[static_cast<std::size_t>(fill[static_cast<std::size_t>(pair_j_[q])]++)] = code + 1;
  }
  incident_valid_ = true;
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
  sorted_.resize(agents_);
  for (int s = 0; s < agents_; ++s) {
    const auto a = static_cast<std::size_t>(cell_agents_[static_cast<std::size_t>(s)]);
    sorted_.x[static_cast<std::size_t>(s)] = p.x[a];
    sorted_.y[static_cast<std::size_t>(s)] = p.y[a];
    sorted_.z[static_cast<std::size_t>(s)] = p.z[a];
  }
  const double *cx = sorted_.x.data(), *cy = sorted_.y.data(), *cz = sorted_.z.data();
  const double box = box_, half = box_ / 2, reach2 = reach_ * reach_;
  const int cells = static_cast<int>(cell_start_.size()) - 1;
  int most = 0;  // the most agents in one cell
  for (int c = 0; c < cells; ++c)
    most = std::max(most, cell_start_[static_cast<std::size_t>(c) + 1] -
                              cell_start_[static_cast<std::size_t>(c)]);
  const auto room = static_cast<std::size_t>(stencil_) * static_cast<std::size_t>(most) + 8;
  candidates_.resize(static_cast<std::size_t>(omp_get_max_threads()));
  for (Candidates& c : candidates_) c.resize(room);
  for (;;) {
    // The rows of the agents of one cell. The partners of agent (or slot) i are the later
    // agents (j > i) within reach in the cells of its stencil, listed cell by cell in
    // stencil order and, within a cell, in increasing order (the order of the force sums,
    // so it must not depend on how the loop runs). The stencil's members are copied once
    // per cell into one contiguous list of candidates, which each member's row then scans.
    // Returns the longest row (which may exceed the capacity).
    auto fill_cell = [&](int cell) {
      const auto c = static_cast<std::size_t>(cell);
      if (cell_start_[c] == cell_start_[c + 1]) return 0.0;
      Candidates& cand = candidates_[static_cast<std::size_t>(omp_get_thread_num())];
      const int* members = cell_agents_.data();
      int m = 0;
      const int* stencil = neighbor_cells_.data() + c * static_cast<std::size_t>(stencil_);
      for (int s = 0; s < stencil_; ++s) {
        const auto other = static_cast<std::size_t>(stencil[s]);
        int k = cell_start_[other];
        const int end = cell_start_[other + 1];
#if defined(__AVX512F__)
        // Eight members at a time (almost every cell is one step): masked loads, full
        // stores (the list has 8 spare entries; the next cell overwrites the excess).
        const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        for (; k < end; k += 8) {
          const int count = std::min(8, end - k);
          const auto live = static_cast<__mmask8>((1u << static_cast<unsigned>(count)) - 1u);
          const auto at = static_cast<std::size_t>(m);
          _mm512_storeu_pd(&cand.x[at], _mm512_maskz_loadu_pd(live, cx + k));
          _mm512_storeu_pd(&cand.y[at], _mm512_maskz_loadu_pd(live, cy + k));
          _mm512_storeu_pd(&cand.z[at], _mm512_maskz_loadu_pd(live, cz + k));
          const __m256i id = slots_ ? _mm256_add_epi32(_mm256_set1_epi32(k), lanes)
                                    : _mm256_maskz_loadu_epi32(live, members + k);
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(&cand.id[at]), id);
          m += count;
        }
#endif
        for (; k < end; ++k, ++m) {
          const auto at = static_cast<std::size_t>(m);
          cand.x[at] = cx[k];
          cand.y[at] = cy[k];
          cand.z[at] = cz[k];
          cand.id[at] = slots_ ? k : members[k];
        }
      }
      int longest = 0;
      for (int k0 = cell_start_[c]; k0 < cell_start_[c + 1]; ++k0) {
        const int i = slots_ ? k0 : members[k0];
        const auto idx = static_cast<std::size_t>(i);
        int* out = rows_.data() + idx * static_cast<std::size_t>(capacity_ + kSpill);
        const double xi = cx[k0], yi = cy[k0], zi = cz[k0];
        int n = 0;
        int t = 0;
#if defined(__AVX512F__)
        // Eight candidates at a time (masked loads past the end); the kept ones are
        // compressed, in order, into the row. Writes past a full row land in its spill
        // slots (the row is then redone larger).
        const __m512d vx = _mm512_set1_pd(xi), vy = _mm512_set1_pd(yi), vz = _mm512_set1_pd(zi);
        const __m512d vbox = _mm512_set1_pd(box), up = _mm512_set1_pd(half),
                      down = _mm512_set1_pd(-half), vreach2 = _mm512_set1_pd(reach2),
                      zero = _mm512_setzero_pd();
        const __m256i vi = _mm256_set1_epi32(i);
        // minimum_image_select(), lane by lane: (d - (d > L/2 ? L : 0)) + (d < -L/2 ? L : 0).
        auto image = [&](__m512d d) {
          const __m512d above =
              _mm512_mask_blend_pd(_mm512_cmp_pd_mask(d, up, _CMP_GT_OQ), zero, vbox);
          const __m512d below =
              _mm512_mask_blend_pd(_mm512_cmp_pd_mask(d, down, _CMP_LT_OQ), zero, vbox);
          return _mm512_add_pd(_mm512_sub_pd(d, above), below);
        };
        for (; t < m; t += 8) {
          const __mmask8 live =
              static_cast<__mmask8>(m - t >= 8 ? 0xff : (1u << static_cast<unsigned>(m - t)) - 1u);
          const auto at = static_cast<std::size_t>(t);
          const __m512d dx = image(_mm512_sub_pd(vx, _mm512_maskz_loadu_pd(live, &cand.x[at])));
          const __m512d dy = image(_mm512_sub_pd(vy, _mm512_maskz_loadu_pd(live, &cand.y[at])));
          const __m512d dz = image(_mm512_sub_pd(vz, _mm512_maskz_loadu_pd(live, &cand.z[at])));
          const __m512d r2 = _mm512_add_pd(
              _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
          const __m256i id = _mm256_maskz_loadu_epi32(live, &cand.id[at]);
          const __mmask8 keep = _mm512_mask_cmp_pd_mask(live, r2, vreach2, _CMP_LT_OQ) &
                                _mm256_cmpgt_epi32_mask(id, vi);
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + std::min(n, capacity_)),
                              _mm256_maskz_compress_epi32(keep, id));
          n += __builtin_popcount(keep);
        }
#endif
        // Branch-free: whether a candidate is within reach is as good as random, and
        // mispredicted branches cost more than the test. Every candidate is written at
        // out[n] and n advances only when it is kept (the spill slots take the writes past
        // a full row, which is then redone larger).
        for (; t < m; ++t) {
          const auto at = static_cast<std::size_t>(t);
          const double dx = minimum_image_select(xi - cand.x[at], box, half);
          const double dy = minimum_image_select(yi - cand.y[at], box, half);
          const double dz = minimum_image_select(zi - cand.z[at], box, half);
          const int j = cand.id[at];
          const bool keep = dx * dx + dy * dy + dz * dz < reach2 && j > i;
          out[std::min(n, capacity_)] = j;
          n += keep ? 1 : 0;
        }
        row_count_[idx] = n;
        longest = std::max(longest, n);
      }
      return static_cast<double>(longest);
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
  incident_valid_ = false;
  // In slot space (agents in cell order) a pair reaching more than half the agents ahead
  // wraps around the box; the first agent such pairs reach.
  wrap_from_ = agents_;
  if (slots_)
    for (std::size_t q = 0; q < pair_i_.size(); ++q)
      if (pair_j_[q] - pair_i_[q] > agents_ / 2) wrap_from_ = std::min(wrap_from_, pair_j_[q]);
}

}  // namespace floc
