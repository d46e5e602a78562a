#include "app/cluster.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "scene/scene.h"

#ifdef FLOC_HAVE_MPI
#include <mpi.h>
#endif

namespace floc {

namespace {

// Set by mpirun (Open MPI), by a PMI/PMIx launcher (srun): floc was started as a rank.
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

bool mpi_started = false;

}  // namespace

std::string Share::label() const {
  if (count == 1) return "";
  return std::string(mpi ? " (rank " : " (shard ") + std::to_string(index + (mpi ? 0 : 1)) + "/" +
         std::to_string(count) + ")";
}

bool built_with_mpi() {
#ifdef FLOC_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Share experiment_share(const std::string& shard, bool merge) {
  Share s;
  s.merge_only = merge;
  if (!shard.empty()) {
    const std::size_t slash = shard.find('/');
    int k = 0, n = 0;
    char tail = 0;
    if (slash == std::string::npos || std::sscanf(shard.c_str(), "%d/%d%c", &k, &n, &tail) != 2 ||
        n < 1 || k < 1 || k > n)
      throw SceneError("--shard " + shard + ": expected K/N with 1 <= K <= N, e.g. --shard 3/8");
    if (merge)
      throw SceneError("--shard and --merge: the merge takes every shard's runs; drop --shard");
    s.index = k - 1;
    s.count = n;
  }
  if (!launched_by_mpi()) return s;
#ifdef FLOC_HAVE_MPI
  if (!shard.empty())
    throw SceneError("--shard under mpirun: the ranks share the runs themselves; drop --shard");
  if (!mpi_started) {
    int ok = 0;
    MPI_Initialized(&ok);
    if (!ok) MPI_Init(nullptr, nullptr);
    mpi_started = true;
  }
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size > 1 && !merge) {
    s.index = rank;
    s.count = size;
    s.mpi = true;
  } else if (size > 1 && merge) {  // one rank merges; the others have nothing to do
    s.mpi = true;
    s.count = size;
    s.index = rank;
  }
  return s;
#else
  return s;  // a floc without MPI under mpirun: every rank would do everything
#endif
}

int all_ranks_done(int code) {
#ifdef FLOC_HAVE_MPI
  if (mpi_started) {
    int worst = code;
    MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return worst;
  }
#endif
  return code;
}

int default_jobs() {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  int local = 1;
  for (const char* v : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "SLURM_NTASKS_PER_NODE"})
    if (const char* s = std::getenv(v); s && std::atoi(s) > 0) {
      local = std::atoi(s);
      break;
    }
  if (!mpi_started && !launched_by_mpi()) local = 1;
  return std::max(1, cores / local);
}

void end_cluster() {
#ifdef FLOC_HAVE_MPI
  if (mpi_started) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
    mpi_started = false;
  }
#endif
}

}  // namespace floc
