#pragma once
// hinflow::study::Parallel — the only place that talks to MPI.
//
// Purpose
//   A study runs the same binary with or without mpirun. Parallel initialises MPI only when the
//   process was started by an MPI launcher (OpenMPI's OMPI_COMM_WORLD_SIZE, or PMIX_RANK /
//   PMI_RANK of other launchers); otherwise it is one rank and never touches MPI, so a plain
//   `hinflow study ...` needs no MPI runtime at all. MPI_Finalize runs in the destructor.
//   The operations are the few a study needs: rank/size, the number of ranks on this node, a
//   barrier, gathering one string per rank on rank 0, and an all-reduce (max) of an integer
//   (the stop signal, so that every rank stops together). They are non-blocking collectives
//   waited for with 20 ms sleeps, so a rank that finished early leaves its core to the others.
// Threads
//   threads_per_rank() = max(1, cores / ranks on this node) unless OMP_NUM_THREADS is set, so
//   several ranks sharing the cores run one OpenMP thread each; apply_thread_policy() sets it,
//   and BLAS to one thread (its summation order depends on its thread count, which would make
//   the results depend on the number of ranks).
// Errors
//   std::runtime_error when MPI_Init fails; abort() ends every rank (MPI_Abort) when one rank
//   cannot go on while the others would wait in a collective.
#include <string>
#include <vector>

namespace hinflow::study {

class Parallel {
 public:
  Parallel();
  ~Parallel();
  Parallel(const Parallel&) = delete;
  Parallel& operator=(const Parallel&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  int local_size() const { return local_size_; }
  bool distributed() const { return mpi_; }

  void barrier();
  /// Every rank passes its string; rank 0 gets all of them in rank order, the others nothing.
  std::vector<std::string> gather(const std::string& mine);
  /// The maximum of v over all ranks, on every rank.
  int max(int v);
  [[noreturn]] void abort(int status);

  /// OpenMP threads a rank should use (see above).
  int threads_per_rank() const;
  /// omp_set_num_threads(threads_per_rank()).
  void apply_thread_policy() const;

  /// True when this process was started by an MPI launcher.
  static bool launched_by_mpi();

 private:
  bool mpi_ = false;
  int rank_ = 0, size_ = 1, local_size_ = 1;
};

}  // namespace hinflow::study
