#pragma once
// Verlet neighbour list built on a cell grid, so the cost of the force loop is O(N).
//
// Each agent's row holds every other agent within R + skin (minimum image) found by a
// cell grid of side >= R + skin. The list stays valid until some agent may have moved by
// skin/2 since the build; the simulation keeps a cheap upper bound on that displacement
// and asks for a rebuild. Rows are full (j in i's row and i in j's row) so each agent's
// force is summed by one thread in a fixed order: results do not depend on thread count.
// Rows are padded to a multiple of kLanes with the agent's own index (masked by the
// force loop), so the loop runs in fixed groups of lanes that vectorise.

#include <vector>

#include "sim/state.h"

namespace floc {

class NeighborList {
 public:
  static constexpr int kLanes = 4;

  /// Sets the geometry. `cutoff` > 0; the list holds pairs closer than cutoff + skin.
  void configure(int agents, double box, double cutoff, double skin);

  /// Rebuilds from wrapped positions (N x 3).
  void build(const Vec3Array& position);

  /// Agent i's partners (a multiple of kLanes entries, padded with i itself).
  int row_length(int i) const {
    const auto k = static_cast<std::size_t>(i);
    return kLanes * (first_block_[k + 1] - first_block_[k]);
  }
  const int* row(int i) const {
    return blocks_.data() + kLanes * static_cast<std::size_t>(first_block_[static_cast<std::size_t>(i)]);
  }
  /// All rows back to back as blocks of kLanes partners (blocks x kLanes).
  const int* blocks() const { return blocks_.data(); }
  /// The agent each block belongs to (blocks), and agent i's first block (agents + 1).
  const int* block_agent() const { return block_agent_.data(); }
  const int* first_block() const { return first_block_.data(); }
  double skin() const { return skin_; }
  int cells_per_side() const { return cells_per_side_; }
  long builds() const { return builds_; }

 private:
  void bin(const Vec3Array& position);

  int agents_ = 0;
  double box_ = 0, reach_ = 0, skin_ = 0;
  int cells_per_side_ = 1;
  int capacity_ = 0;                     // row stride, a multiple of kLanes
  long builds_ = 0;
  std::vector<int> neighbors_;           // agents x capacity_
  std::vector<int> padded_count_;        // agents
  std::vector<int> blocks_;              // the rows compacted, blocks x kLanes
  std::vector<int> block_agent_;         // blocks
  std::vector<int> first_block_;         // agents + 1
  std::vector<int> cell_of_;             // agents
  std::vector<int> cell_start_;          // cells + 1, counting sort offsets
  std::vector<int> cell_agents_;         // agents, sorted by cell then index
  std::vector<int> neighbor_cells_;      // cells x stencil_, each cell's distinct neighbours
  int stencil_ = 27;
};

}  // namespace floc
