#pragma once
// Verlet neighbour list built on a cell grid, so the cost of the force loop is O(N).
//
// The list holds every pair (i < j) closer than R + skin (minimum image), found with a cell
// grid of side >= R + skin. It stays valid until some agent may have moved by skin/2 since
// the build; the simulation keeps a cheap upper bound on that displacement and asks for a
// rebuild. Each pair's force is computed once (Newton's third law) and then added to both
// agents in increasing pair order (pair_kernel.cpp: each agent's sum gathered from the stored
// forces of its pairs by second member, then of its own, for lists that fit in L2; otherwise
// each reaction as its force is computed, then each agent's own pairs); on several threads, when
// the caller stores its agents in slot order (relabel_agents_as_slots, as Simulation does from
// kParallelAgents on), by each thread over its own range of agents (forces.cpp); otherwise
// serially. All give the same bits. The order of each row (stencil cells in order, then increasing
// index) is part of the results.

#include <vector>

#include "sim/state.h"

namespace floc {

/// The skin Simulation gives its list: a tenth of R (rebuilds every ~R/(20 v0 dt) steps,
/// few wasted pairs).
inline double list_skin(double cutoff) {
  return 0.1 * cutoff;
}

/// The mean number of `agents` (uniform in a cube of side `box`) within `reach` of a point,
/// all of them once reach >= L: the first guess of a row's length, and the memory estimate.
double mean_within_reach(int agents, double box, double reach);

class NeighborList {
 public:
  /// Sets the geometry. `cutoff` > 0; the list holds pairs closer than cutoff + skin.
  void configure(int agents, double box, double cutoff, double skin);

  /// Rebuilds from wrapped positions (N x 3). `threaded` lists the pairs in slot space
  /// (agents renumbered in cell order, see order()), for the multi-threaded force loop;
  /// otherwise pairs are in agent space.
  void build(const Vec3Array& position, bool threaded);

  /// True if pairs number slots, not agents.
  bool slots() const { return slots_; }
  /// Slot s is agent order()[s] (agents sorted by cell at the last build).
  const int* order() const { return cell_agents_.data(); }
  /// After the caller has reordered its agents into slot order (agent s := old agent
  /// order()[s]), slots and agents coincide: order() becomes the identity.
  void relabel_agents_as_slots();
  /// True after relabel_agents_as_slots() (until the next build).
  bool identity_order() const { return identity_order_; }

  int pair_count() const { return static_cast<int>(pair_i_.size()); }
  /// The pairs: first and second member (agents, or slots if slots()), first < second.
  const int* pair_i() const { return pair_i_.data(); }
  const int* pair_j() const { return pair_j_.data(); }
  /// Pairs are grouped by first agent: agent i's are [first_pair()[i], first_pair()[i+1]).
  const int* first_pair() const { return first_pair_.data(); }
  /// The pairs by second member: agent j's are incoming()[first_incoming()[j] ..
  /// first_incoming()[j + 1]), pair numbers in increasing order.
  const int* first_incoming() const { return first_incoming_.data(); }
  const int* incoming() const { return incoming_.data(); }
  /// Slot lists: the first slot that a pair wrapping around the box reaches from more than
  /// half the agents back (the last layer of cells pairs with the first); the number of
  /// agents if none, and always for agent-space lists.
  int wrap_from() const { return wrap_from_; }

  double skin() const { return skin_; }
  int cells_per_side() const { return cells_per_side_; }
  long builds() const { return builds_; }

 private:
  void bin(const Vec3Array& position);

  int agents_ = 0;
  double box_ = 0, reach_ = 0, skin_ = 0;
  int cells_per_side_ = 1;
  int capacity_ = 0;  // longest row rows_ holds
  // Spare slots after each row: the build writes up to 8 entries past a full row.
  static constexpr int kSpill = 8;
  long builds_ = 0;
  int wrap_from_ = 0;
  std::vector<int> rows_;             // agents x capacity_: partners j > i of each i
  std::vector<int> row_count_;        // agents
  std::vector<int> pair_i_, pair_j_;  // pairs
  std::vector<int> first_pair_;       // agents + 1
  std::vector<int> first_incoming_;   // agents + 1
  std::vector<int> incoming_;         // pairs, by second member
  bool slots_ = false;
  bool identity_order_ = false;
  Vec3Array sorted_;                 // build positions in cell (slot) order (+ 8 spare)
  std::vector<int> cell_of_;         // agents
  std::vector<int> cell_start_;      // cells + 1, counting sort offsets
  std::vector<int> sort_fill_;       // counting sort scratch
  std::vector<int> cell_agents_;     // agents (+ 8 spare), sorted by cell then index
  std::vector<int> neighbor_cells_;  // cells x stencil_, each cell's distinct neighbours
  // One cell's stencil members, in stencil order: positions and agent (or slot) numbers.
  struct Candidates {
    std::vector<double> x, y, z;
    std::vector<int> id;
    void resize(std::size_t n) {
      x.resize(n);
      y.resize(n);
      z.resize(n);
      id.resize(n);
    }
  };
  std::vector<Candidates> candidates_;  // per thread
  int stencil_ = 27;
};

}  // namespace floc
