#pragma once
// The ranks of an MPI run, and the few collective operations granwave needs: a thin wrapper over
// MPI's C API (OpenMPI from Debian). One process without MPI when granwave is not started by
// mpirun, or built without MPI (GRANWAVE_MPI=OFF): every operation is then a no-op or a copy.
//
// Every call is made by all ranks, in the same order (they are collective), except exchange(),
// which pairs a rank with the ranks below and above it. The time spent inside these calls is
// summed (communication_seconds), for the scaling table.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "granwave/core/error.hpp"

namespace granwave {

class Communicator {
 public:
  Communicator() = default;  // one process

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  bool distributed() const { return size_ > 1; }

  int max(int value) const;                  // over all ranks
  void max(std::span<double> values) const;  // element-wise, in place, every rank gets the maxima
  long sum(long value) const;                // over all ranks
  void sum(std::span<double> values) const;  // element-wise, in place, every rank gets the sums
  void broadcast(std::string& text) const;   // from the root

  // Sends to_down to rank()-1 and to_up to rank()+1 (none at the ends) and receives what those
  // ranks send back, resizing from_down / from_up to what arrives.
  void exchange(std::span<const double> to_down, std::span<const double> to_up, std::vector<double>& from_down,
                std::vector<double>& from_up) const;

  // The same when the sizes are known on both sides (from_down / from_up already sized): one
  // round of messages instead of two.
  void exchange_known(std::span<const double> to_down, std::span<const double> to_up, std::span<double> from_down,
                      std::span<double> from_up) const;

  // The concatenation, in rank order, of every rank's `mine`, on the root (empty elsewhere).
  std::vector<double> gather(std::span<const double> mine) const;
  // The concatenation, in rank order, of every rank's `mine`, on every rank.
  std::vector<double> all_gather(std::span<const double> mine) const;

  double communication_seconds() const { return seconds_; }

 private:
  friend class MpiSession;
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
  mutable double seconds_ = 0.0;
};

// Initialises MPI for the life of the program when it was started by an MPI launcher (mpirun,
// mpiexec: recognised by their environment), and finalises it at the end. Without a launcher,
// MPI is not touched and world() is a single process.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  const Communicator& world() const { return world_; }
  // Ends every rank at once with `code` (for an error that only some ranks saw).
  [[noreturn]] void abort(int code) const;

 private:
  Communicator world_;
};

// Runs `work` on the root only (output files); an Error it throws is thrown on every rank, with
// the same message, so that all ranks stop together instead of waiting for the root.
template <class Work>
void on_root(const Communicator& comm, Work&& work) {
  if (!comm.distributed()) {
    work();
    return;
  }
  std::string failure;
  if (comm.root()) {
    try {
      work();
    } catch (const Error& e) {
      failure = e.what();
      if (failure.empty()) failure = "the root rank failed";
    }
  }
  comm.broadcast(failure);
  if (!failure.empty()) throw Error(failure);
}

// Ranks sharing this machine under the launcher (1 without one): for the default thread count.
int ranks_on_this_machine();

}  // namespace granwave
