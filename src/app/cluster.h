#pragma once
// An experiment's runs spread over processes: `--shard K/N` (a Slurm job array, no MPI:
// process K of N does its share, `--merge` writes the tables afterwards) or the ranks of
// `mpirun -np N floc experiment ...` (floc built with Open MPI: rank 0 merges once every
// rank is done). Run k of an experiment belongs to share k mod N: each run is the same
// `floc run` wherever it goes, so the files are those of one process doing them all.

#include <cstddef>
#include <string>
#include <vector>

namespace floc {

/// This process's share of an experiment's runs.
struct Share {
  int index = 0;  ///< 0 .. count - 1
  int count = 1;
  bool mpi = false;         ///< the ranks of an MPI job (rank 0 merges)
  bool merge_only = false;  ///< --merge: run nothing, write the tables from complete runs
  bool mine(std::size_t k) const {
    return static_cast<int>(k % static_cast<std::size_t>(count)) == index;
  }
  /// Whether this process writes the tables and figures: the whole experiment, --merge, or
  /// rank 0 of an MPI job.
  bool merges() const { return mpi ? index == 0 : count == 1 || merge_only; }
  /// " (shard K/N)", or "" for the whole experiment.
  std::string label() const;
};

/// The share from --shard ("" or "K/N", 1 <= K <= N) and --merge, or from MPI when floc was
/// started by mpirun (then --shard is refused). Throws SceneError for a bad --shard.
Share experiment_share(const std::string& shard, bool merge);

/// Waits for every rank of an MPI job and returns the worst (largest) exit code of all;
/// without MPI, `code`.
int all_ranks_done(int code);

/// Runs at once per process by default: the cores, shared among the ranks on this node.
int default_jobs();

/// Ends MPI if it was started (at exit of an experiment command).
void end_cluster();

/// Whether this floc was built with MPI.
bool built_with_mpi();

}  // namespace floc
