#include "tiled_ecm/mpi/mpi_comm.h"

#include <climits>
#include <cstdlib>
#include <stdexcept>

namespace tecm {
namespace {

/// Messages go in pieces of at most this many bytes (MPI counts are ints).
constexpr std::size_t kPiece = std::size_t{1} << 30;

}  // namespace

MpiComm::MpiComm(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

void MpiComm::send(int to, int tag, std::string_view bytes) {
  // The length first, then the pieces: a record of any size.
  std::uint64_t n = bytes.size();
  MPI_Send(&n, 1, MPI_UINT64_T, to, tag, comm_);
  for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
    const std::size_t len = std::min(kPiece, bytes.size() - at);
    MPI_Send(bytes.data() + at, static_cast<int>(len), MPI_BYTE, to, tag, comm_);
  }
  sent_ += sizeof n + bytes.size();
}

void MpiComm::take(const MPI_Status& status, std::string& bytes) {
  std::uint64_t n = 0;
  MPI_Recv(&n, 1, MPI_UINT64_T, status.MPI_SOURCE, status.MPI_TAG, comm_, MPI_STATUS_IGNORE);
  bytes.resize(n);
  for (std::size_t at = 0; at < n; at += kPiece) {
    const std::size_t len = std::min<std::size_t>(kPiece, n - at);
    MPI_Recv(bytes.data() + at, static_cast<int>(len), MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, comm_,
             MPI_STATUS_IGNORE);
  }
}

bool MpiComm::poll(int tag, int& from, std::string& bytes) {
  int flag = 0;
  MPI_Status status;
  MPI_Iprobe(MPI_ANY_SOURCE, tag, comm_, &flag, &status);
  if (!flag) return false;
  from = status.MPI_SOURCE;
  take(status, bytes);
  return true;
}

void MpiComm::receive(int& from, int tag, std::string& bytes) {
  MPI_Status status;
  MPI_Probe(from == kAnyRank ? MPI_ANY_SOURCE : from, tag, comm_, &status);
  from = status.MPI_SOURCE;
  take(status, bytes);
}

void MpiComm::broadcast(int root, std::string& bytes) {
  std::uint64_t n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, root, comm_);
  bytes.resize(n);
  for (std::size_t at = 0; at < n; at += kPiece) {
    const std::size_t len = std::min<std::size_t>(kPiece, n - at);
    MPI_Bcast(bytes.data() + at, static_cast<int>(len), MPI_BYTE, root, comm_);
  }
  if (rank_ == root) sent_ += (sizeof n + n) * static_cast<std::uint64_t>(size_ - 1);
}

void MpiComm::abort(int code) {
  MPI_Abort(comm_, code);
  std::abort();  // MPI_Abort does not return
}

}  // namespace tecm
