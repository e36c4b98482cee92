#include "hinflow/study/parallel.hpp"

#include <mpi.h>
#include <omp.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "hinflow/io/interrupt.hpp"

// OpenBLAS's own thread count (weak: absent with another BLAS).
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace hinflow::study {

namespace {
// Waits for a non-blocking collective while sleeping between tests: a rank that is done early
// must not spin (OpenMPI's blocking collectives poll at 100 % CPU) on cores that the other
// ranks' designs need.
void idle_wait(MPI_Request& req) {
  int done = 0;
  for (MPI_Test(&req, &done, MPI_STATUS_IGNORE); !done; MPI_Test(&req, &done, MPI_STATUS_IGNORE))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
}
}  // namespace

bool Parallel::launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

Parallel::Parallel() {
  if (!launched_by_mpi()) return;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised && MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw std::runtime_error("MPI_Init failed");
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &local_size_);
  MPI_Comm_free(&node);
  // The MPI library may have installed its own handlers: ours set the cooperative stop flag.
  io::install_interrupt_handlers();
}

Parallel::~Parallel() {
  if (!mpi_) return;
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

void Parallel::barrier() {
  if (!mpi_) return;
  MPI_Request req;
  MPI_Ibarrier(MPI_COMM_WORLD, &req);
  idle_wait(req);
}

std::vector<std::string> Parallel::gather(const std::string& mine) {
  if (!mpi_) return {mine};
  int n = static_cast<int>(mine.size());
  std::vector<int> sizes(rank_ == 0 ? size_ : 0);
  MPI_Request req;
  MPI_Igather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
  idle_wait(req);
  std::vector<int> displs(sizes.size());
  int total = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i) displs[i] = total, total += sizes[i];
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Igatherv(mine.data(), n, MPI_CHAR, all.data(), sizes.data(), displs.data(), MPI_CHAR, 0, MPI_COMM_WORLD, &req);
  idle_wait(req);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < sizes.size(); ++i)
    out.push_back(all.substr(static_cast<std::size_t>(displs[i]), static_cast<std::size_t>(sizes[i])));
  return out;
}

int Parallel::max(int v) {
  if (!mpi_) return v;
  int out = v;
  MPI_Request req;
  MPI_Iallreduce(&v, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD, &req);
  idle_wait(req);
  return out;
}

void Parallel::abort(int status) {
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, status);
  std::exit(status);
}

int Parallel::threads_per_rank() const {
  if (const char* e = std::getenv("OMP_NUM_THREADS"); e != nullptr && std::atoi(e) > 0) return std::atoi(e);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, cores / std::max(1, local_size_));
}

void Parallel::apply_thread_policy() const {
  omp_set_num_threads(threads_per_rank());
  // BLAS on one thread: OpenBLAS sums in a thread-count-dependent order (the sensor rms of an
  // uncontrolled nonlinear run at Re 8000 differs by 1e-14 between 1 and 2 BLAS threads),
  // and its default thread count follows the cores a rank is bound to, so it would differ
  // between 1 and N ranks. The frequency responses set the same (freqresp.cpp).
  if (openblas_set_num_threads) openblas_set_num_threads(1);
}

}  // namespace hinflow::study
