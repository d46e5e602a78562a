#pragma once
// Loops over agents that use OpenMP threads only when there are enough agents to pay for
// them. (An `omp parallel if(false)` region still costs a trip through the runtime, which
// is a large part of a 3-microsecond step for N = 200.) Each agent's work is independent,
// and max() is exact, so the results do not depend on the thread count.

#include <omp.h>

#include <algorithm>

namespace floc {

/// Agents from which loops run on several threads.
inline constexpr int kParallelAgents = 2048;

/// Start of thread t's share of [0, n) split into `threads` contiguous ranges.
inline int range_begin(int n, int t, int threads) {
  return static_cast<int>(static_cast<long>(n) * t / threads);
}

/// Calls body(i) for i in [0, n).
template <class Body>
void for_each_agent(int n, Body&& body) {
  if (n < kParallelAgents) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) body(i);
}

/// Splits [0, n) into one contiguous range per thread and calls body(begin, end) on each.
template <class Body>
void for_each_agent_range(int n, Body&& body) {
  if (n < kParallelAgents) {
    body(0, n);
    return;
  }
#pragma omp parallel
  {
    const int t = omp_get_thread_num(), threads = omp_get_num_threads();
    body(range_begin(n, t, threads), range_begin(n, t + 1, threads));
  }
}

/// Calls body(i) for i in [0, n) and returns the largest value it returned (0 if none).
template <class Body>
double max_over_agents(int n, Body&& body) {
  double m = 0;
  if (n < kParallelAgents) {
    for (int i = 0; i < n; ++i) m = std::max(m, body(i));
    return m;
  }
#pragma omp parallel for schedule(static) reduction(max : m)
  for (int i = 0; i < n; ++i) m = std::max(m, body(i));
  return m;
}

/// Splits [0, n) as for_each_agent_range and returns the largest value body(begin, end)
/// returned (0 if none). For bodies that vectorise their own range (omp simd reductions).
template <class Body>
double max_over_agent_ranges(int n, Body&& body) {
  if (n < kParallelAgents) return n > 0 ? std::max(0.0, body(0, n)) : 0.0;
  double m = 0;
#pragma omp parallel reduction(max : m)
  {
    const int t = omp_get_thread_num(), threads = omp_get_num_threads();
    m = std::max(m, body(range_begin(n, t, threads), range_begin(n, t + 1, threads)));
  }
  return m;
}

}  // namespace floc
