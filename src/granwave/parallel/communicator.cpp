#include "granwave/parallel/communicator.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>

#ifdef GRANWAVE_HAVE_MPI
#include <mpi.h>
#endif

namespace granwave {

namespace {

// Adds the wall time of a scope to a counter.
class Stopwatch {
 public:
  explicit Stopwatch(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

const char* launcher_variable(const char* name) {
  const char* v = std::getenv(name);
  return (v && *v) ? v : nullptr;
}

bool started_by_launcher() {
  return launcher_variable("OMPI_COMM_WORLD_SIZE") || launcher_variable("PMIX_RANK") || launcher_variable("PMI_SIZE");
}

}  // namespace

int ranks_on_this_machine() {
  if (const char* v = launcher_variable("OMPI_COMM_WORLD_LOCAL_SIZE")) return std::max(1, std::atoi(v));
  return 1;
}

#ifdef GRANWAVE_HAVE_MPI

MpiSession::MpiSession(int& argc, char**& argv) {
  if (!started_by_launcher()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);  // OpenMP threads inside a rank make no MPI calls
  world_.mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &world_.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &world_.size_);
}

MpiSession::~MpiSession() {
  if (world_.mpi_) MPI_Finalize();
}

void MpiSession::abort(int code) const {
  if (world_.mpi_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

int Communicator::max(int value) const {
  if (!mpi_) return value;
  Stopwatch w(seconds_);
  int out = value;
  MPI_Allreduce(&value, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

void Communicator::max(std::span<double> values) const {
  if (!mpi_ || values.empty()) return;
  Stopwatch w(seconds_);
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}

long Communicator::sum(long value) const {
  if (!mpi_) return value;
  Stopwatch w(seconds_);
  long out = value;
  MPI_Allreduce(&value, &out, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  return out;
}

void Communicator::sum(std::span<double> values) const {
  if (!mpi_ || values.empty()) return;
  Stopwatch w(seconds_);
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
}

void Communicator::broadcast(std::string& text) const {
  if (!mpi_) return;
  Stopwatch w(seconds_);
  long n = static_cast<long>(text.size());
  MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  text.resize(static_cast<std::size_t>(n));
  if (n) MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
}

void Communicator::exchange(std::span<const double> to_down, std::span<const double> to_up,
                            std::vector<double>& from_down, std::vector<double>& from_up) const {
  from_down.clear();
  from_up.clear();
  if (!mpi_) return;
  Stopwatch w(seconds_);
  const int down = rank_ > 0 ? rank_ - 1 : MPI_PROC_NULL;
  const int up = rank_ + 1 < size_ ? rank_ + 1 : MPI_PROC_NULL;
  // sizes first, then the data; tags keep the two directions apart
  long send_sizes[2] = {static_cast<long>(to_down.size()), static_cast<long>(to_up.size())};
  long recv_sizes[2] = {0, 0};  // from down, from up
  MPI_Request requests[4];
  MPI_Irecv(&recv_sizes[0], 1, MPI_LONG, down, 1, MPI_COMM_WORLD, &requests[0]);
  MPI_Irecv(&recv_sizes[1], 1, MPI_LONG, up, 0, MPI_COMM_WORLD, &requests[1]);
  MPI_Isend(&send_sizes[0], 1, MPI_LONG, down, 0, MPI_COMM_WORLD, &requests[2]);
  MPI_Isend(&send_sizes[1], 1, MPI_LONG, up, 1, MPI_COMM_WORLD, &requests[3]);
  MPI_Waitall(4, requests, MPI_STATUSES_IGNORE);
  from_down.resize(static_cast<std::size_t>(recv_sizes[0]));
  from_up.resize(static_cast<std::size_t>(recv_sizes[1]));
  MPI_Irecv(from_down.data(), static_cast<int>(from_down.size()), MPI_DOUBLE, down, 3, MPI_COMM_WORLD, &requests[0]);
  MPI_Irecv(from_up.data(), static_cast<int>(from_up.size()), MPI_DOUBLE, up, 2, MPI_COMM_WORLD, &requests[1]);
  MPI_Isend(to_down.data(), static_cast<int>(to_down.size()), MPI_DOUBLE, down, 2, MPI_COMM_WORLD, &requests[2]);
  MPI_Isend(to_up.data(), static_cast<int>(to_up.size()), MPI_DOUBLE, up, 3, MPI_COMM_WORLD, &requests[3]);
  MPI_Waitall(4, requests, MPI_STATUSES_IGNORE);
}

void Communicator::exchange_known(std::span<const double> to_down, std::span<const double> to_up,
                                  std::span<double> from_down, std::span<double> from_up) const {
  if (!mpi_) return;
  Stopwatch w(seconds_);
  const int down = rank_ > 0 ? rank_ - 1 : MPI_PROC_NULL;
  const int up = rank_ + 1 < size_ ? rank_ + 1 : MPI_PROC_NULL;
  MPI_Request requests[4];
  MPI_Irecv(from_down.data(), static_cast<int>(from_down.size()), MPI_DOUBLE, down, 5, MPI_COMM_WORLD, &requests[0]);
  MPI_Irecv(from_up.data(), static_cast<int>(from_up.size()), MPI_DOUBLE, up, 4, MPI_COMM_WORLD, &requests[1]);
  MPI_Isend(to_down.data(), static_cast<int>(to_down.size()), MPI_DOUBLE, down, 4, MPI_COMM_WORLD, &requests[2]);
  MPI_Isend(to_up.data(), static_cast<int>(to_up.size()), MPI_DOUBLE, up, 5, MPI_COMM_WORLD, &requests[3]);
  MPI_Waitall(4, requests, MPI_STATUSES_IGNORE);
}

namespace {

std::vector<double> gather_impl(std::span<const double> mine, int size, bool everyone, bool root) {
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size));
  if (everyone) MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  else MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<double> out;
  if (everyone || root) {
    long total = 0;
    for (int r = 0; r < size; ++r) offsets[r] = static_cast<int>(total), total += counts[r];
    if (total > 2147483647L) throw std::length_error("gather: more than 2^31 values");
    out.resize(static_cast<std::size_t>(total));
  }
  if (everyone) {
    MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, out.data(), counts.data(), offsets.data(), MPI_DOUBLE, MPI_COMM_WORLD);
  } else {
    MPI_Gatherv(mine.data(), n, MPI_DOUBLE, out.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  }
  return out;
}

}  // namespace

std::vector<double> Communicator::gather(std::span<const double> mine) const {
  if (!mpi_) return {mine.begin(), mine.end()};
  Stopwatch w(seconds_);
  return gather_impl(mine, size_, false, root());
}

std::vector<double> Communicator::all_gather(std::span<const double> mine) const {
  if (!mpi_) return {mine.begin(), mine.end()};
  Stopwatch w(seconds_);
  return gather_impl(mine, size_, true, root());
}

#else  // one process: MPI not built in

MpiSession::MpiSession(int&, char**&) {}
MpiSession::~MpiSession() = default;
void MpiSession::abort(int code) const { std::exit(code); }
int Communicator::max(int value) const { return value; }
void Communicator::max(std::span<double>) const {}
long Communicator::sum(long value) const { return value; }
void Communicator::sum(std::span<double>) const {}
void Communicator::broadcast(std::string&) const {}
void Communicator::exchange(std::span<const double>, std::span<const double>, std::vector<double>& from_down,
                            std::vector<double>& from_up) const {
  from_down.clear();
  from_up.clear();
}
void Communicator::exchange_known(std::span<const double>, std::span<const double>, std::span<double>,
                                  std::span<double>) const {}
std::vector<double> Communicator::gather(std::span<const double> mine) const { return {mine.begin(), mine.end()}; }
std::vector<double> Communicator::all_gather(std::span<const double> mine) const { return {mine.begin(), mine.end()}; }

#endif

}  // namespace granwave
