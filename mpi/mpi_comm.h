// Comm (src/pipeline/distributed.h) over MPI: the ranks of MPI_COMM_WORLD.
// The build calls it from one thread at a time, so MPI_THREAD_SERIALIZED is
// all it needs.  MPI's own errors stay fatal (MPI_ERRORS_ARE_FATAL): mpirun
// then ends every rank, so a broken link never leaves one waiting.
#pragma once

#include <mpi.h>

#include "tiled_ecm/src/pipeline/distributed.h"

namespace tecm {

class MpiComm final : public Comm {
 public:
  explicit MpiComm(MPI_Comm comm);
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void send(int to, int tag, std::string_view bytes) override;
  bool poll(int tag, int& from, std::string& bytes) override;
  void receive(int& from, int tag, std::string& bytes) override;
  void broadcast(int root, std::string& bytes) override;
  std::uint64_t bytes_sent() const override { return sent_; }
  [[noreturn]] void abort(int code) override;

 private:
  /// Receives the message `status` describes.
  void take(const MPI_Status& status, std::string& bytes);

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::uint64_t sent_ = 0;
};

}  // namespace tecm
