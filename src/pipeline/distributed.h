// The tile-major build spread over processes (DESIGN.md §14; the MPI binary,
// mpi/, is the one user): every rank reads and normalizes the scene, builds
// the tiles of its contiguous Morton range (balanced by sites), and keeps
// each finished tile's part in a spool file beside the output; only portals,
// per-tile summaries and control messages travel between ranks, up a binary
// merge tree to rank 0, which links the portals and writes the one file,
// bitwise the file of one process with the same tile size.  The pipeline
// knows processes only through Comm, so it needs no MPI itself.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

/// Messages between the ranks of one build.  A rank sends and receives from
/// one thread at a time (the build calls it from its serial stages only).
class Comm {
 public:
  static constexpr int kAnyRank = -1;
  virtual ~Comm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Sends `bytes` to rank `to` under `tag`.
  virtual void send(int to, int tag, std::string_view bytes) = 0;
  /// A message of `tag` that has arrived (from any rank), without waiting:
  /// false if there is none.
  virtual bool poll(int tag, int& from, std::string& bytes) = 0;
  /// Waits for a message of `tag` from `from` (kAnyRank: any); sets `from`.
  virtual void receive(int& from, int tag, std::string& bytes) = 0;
  /// Rank `root`'s bytes on every rank.
  virtual void broadcast(int root, std::string& bytes) = 0;
  /// Bytes this rank has sent so far (messages and broadcasts).
  virtual std::uint64_t bytes_sent() const = 0;
  /// Ends every rank now with exit code `code`: for a failure the others
  /// cannot be told of in step (an exception).
  [[noreturn]] virtual void abort(int code) = 0;
};

/// Every rank gets the same answer: ok if every rank's `mine` is, else the
/// failure of the lowest rank that failed.  Collective: every rank calls it.
Status agree(Comm& comm, const Status& mine);

/// Rank 0's sites on every rank (collective); a damaged broadcast is an
/// internal error.
Status broadcast_sites(Comm& comm, Sites& sites);

/// Every rank's `counts` summed, element by element, on rank 0 (elsewhere:
/// its own).  Collective.
std::vector<std::uint64_t> sum_on_rank0(Comm& comm, std::vector<std::uint64_t> counts);

/// What each rank did, for the summary and --stats (BuildResult::ranks).
struct RankSummary {
  std::uint32_t tiles = 0;
  std::uint64_t sites = 0;  ///< sites of its tiles' final windows, summed
  /// Wall seconds from the start of its tiles to the last one done (rank 0:
  /// with the parts it copied meanwhile); not the wait for the others.
  double tile_seconds = 0;
  double peak_rss_mib = 0;        ///< its peak resident memory when it handed its records up
  std::uint64_t bytes_sent = 0;   ///< what it sent to other ranks
  std::uint64_t spool_bytes = 0;  ///< its tiles' parts in its spool file
};

/// A failure planted for the tests (TECM_TEST_FAIL_TILE=ID): tile ID fails as a
/// bad tile would, in the one-process and the distributed build alike.
Status injected_tile_failure(std::uint32_t id, const std::string& tile);

}  // namespace tecm
