// The distributed tile-major build (distributed.h, DESIGN.md §14).
//
// The protocol, every rank in the same order:
//  1. the tiling (chosen by every rank alike) and its share: a contiguous run
//     of the Morton order, cut where the running sum of work (sites in the
//     core plus a fixed cost per tile) crosses the rank's slice (rank 0's
//     smaller by the copy it also does); rank 0 opens the file, and learns
//     every rank's spool;
//  2. its tiles, in id order, through the same pipeline as one process, each
//     finished part appended to the rank's spool and its portals kept; ranks
//     > 0 tell rank 0 how many tiles they finished and where their parts are
//     (at most four times a second) and look for an abort; rank 0 copies each
//     part into the file through the one writer in tile-id order as soon as
//     it and every tile before it are spooled, so the bytes are those of one
//     process;
//  3. each rank tells rank 0 it is done (or failed: then rank 0 tells the
//     others to stop), and rank 0 tells every rank whether to go on;
//  4. the portals and tile rows go up a binary tree;
//  5. rank 0 links the portals and finishes the file; every rank learns
//     whether it worked.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/merge/portals.h"
#include "tiled_ecm/src/bytes.h"
#include "tiled_ecm/src/memory.h"
#include "tiled_ecm/src/pipeline/stages.h"
#include "tiled_ecm/src/pipeline/tile_spool.h"

namespace tecm {
namespace {

enum Tag : int { kControl = 11, kAbort = 12, kGather = 13, kAgree = 14, kSpool = 15 };
enum class Control : std::uint8_t { progress = 1, done = 2 };

/// A tile's work in the share of ranks: its sites plus this many.
constexpr std::uint64_t kTileCost = 16;

void put_status(ByteWriter& w, const Status& s) {
  w.put(s.code());
  w.put_string(s.message());
  w.put_string(s.where().file);
  w.put(s.where().line);
  w.put(s.where().column);
}

Status get_status(ByteReader& r) {
  StatusCode code{};
  std::string message, file;
  std::uint64_t line = 0;
  std::uint32_t column = 0;
  if (!r.get(code) || !r.get_string(message) || !r.get_string(file) || !r.get(line) || !r.get(column))
    return Status::internal("distributed build: a damaged status message");
  SourceLocation where{std::move(file), line, column};
  switch (code) {
    case StatusCode::ok:
      return {};
    case StatusCode::bad_input:
      return Status::bad_input(std::move(message), std::move(where));
    case StatusCode::usage:
      return Status::usage(std::move(message));
    case StatusCode::io_error:
      return Status::io_error(std::move(message), std::move(where));
    case StatusCode::unavailable:
      return Status::unavailable(std::move(message));
    default:
      return Status::internal(std::move(message));
  }
}

/// Rank 0 also copies every part into the file, which costs about this
/// share of the tiles' work (measured on gen huge: 3.5% at 1M segments, 4.5%
/// at 10M, --tile 4096, no deflate); its own share of tiles is smaller by it.
constexpr long double kCopyCost = 0.04L;

/// Each rank's share of the Morton order: owner[k] for the k-th tile of it.
std::vector<int> share_tiles(const Sites& sites, const TileGrid& grid, const std::vector<std::uint32_t>& order,
                             int ranks) {
  std::vector<std::uint64_t> work(grid.count(), kTileCost);
  auto tile_of = [&](const IPoint& p) {
    const auto ix = std::min<std::int64_t>((p.x - grid.ox) / grid.size, grid.nx - 1);
    const auto iy = std::min<std::int64_t>((p.y - grid.oy) / grid.size, grid.ny - 1);
    return static_cast<std::uint64_t>(iy) * grid.nx + static_cast<std::uint64_t>(ix);
  };
  for (const IPoint& p : sites.points) ++work[tile_of(p)];
  for (const SiteSegment& s : sites.segments) ++work[tile_of(sites.points[s.a])];
  long double total = 0;
  for (const std::uint64_t w : work) total += static_cast<long double>(w);
  // Rank 0's slice is [0, first), rank r's [first + (r - 1) * rest, first + r * rest)
  // (ranks > 1: one process never comes here).
  const long double first = std::max<long double>(0, (1 - (ranks - 1) * kCopyCost) / ranks);
  const long double rest = (1 - first) / (ranks - 1);
  std::vector<int> owner(order.size());
  long double before = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto w = static_cast<long double>(work[order[k]]);
    // The rank whose slice holds the middle of this tile's work.
    const long double middle = (before + w / 2) / total;
    owner[k] = middle < first ? 0 : std::min(ranks - 1, 1 + static_cast<int>((middle - first) / rest));
    before += w;
  }
  return owner;
}

/// Where a tile's part is: in rank `rank`'s spool at `offset`.
struct Location {
  std::uint32_t id = 0, rank = 0;
  std::uint64_t offset = 0, size = 0;
};

/// What a tile's row of the result says.
struct TileRecord {
  std::uint32_t id = 0;
  TileSummary summary;
  std::uint8_t skipped = 0;
};

/// What goes up the merge tree: the portals, every tile's row, each rank's
/// share, and the sums.
struct Gathered {
  std::vector<TileRecord> records;
  double phase_seconds[TileOutput::kPhases] = {};
  std::uint32_t first_fallback = ~0u;  ///< the lowest tile id whose diagram fell back
  std::string fallback_reason;
  struct Rank {
    std::uint32_t rank = 0;
    RankSummary summary;
  };
  std::vector<Rank> ranks;

  std::string pack(const PortalMerge& merge) const {
    ByteWriter w;
    w.put_string(merge.pack());
    w.put_vector(records);
    for (const double s : phase_seconds) w.put(s);
    w.put(first_fallback);
    w.put_string(fallback_reason);
    w.put_vector(ranks);
    return std::move(w.bytes());
  }

  Status unpack(std::string_view bytes, PortalMerge& merge) {
    ByteReader r(bytes);
    std::string portals, reason;
    std::vector<TileRecord> more;
    std::vector<Rank> rows;
    double phases[TileOutput::kPhases] = {};
    std::uint32_t fallback = 0;
    bool ok = r.get_string(portals) && r.get_vector(more);
    for (double& s : phases) ok = ok && r.get(s);
    ok = ok && r.get(fallback) && r.get_string(reason) && r.get_vector(rows);
    if (!ok || !r.done()) return Status::internal("distributed build: damaged records from another rank");
    TECM_RETURN_IF_ERROR(merge.unpack(portals));
    records.insert(records.end(), more.begin(), more.end());
    for (int k = 0; k < TileOutput::kPhases; ++k) phase_seconds[k] += phases[k];
    if (fallback < first_fallback) {
      first_fallback = fallback;
      fallback_reason = std::move(reason);
    }
    ranks.insert(ranks.end(), rows.begin(), rows.end());
    return {};
  }
};

/// Rank 0's copy of the parts into the file: each in tile-id order as soon
/// as it and every tile before it are in some rank's spool, so the copy runs
/// beside the other ranks' tiles instead of after them.
class PartCopier {
 public:
  PartCopier(TileMajorWriter& writer, std::uint64_t count, std::vector<std::string> spools)
      : writer_(writer), where_(count), known_(count, 0), paths_(std::move(spools)), readers_(paths_.size()) {}

  /// A tile's part is in a spool (flushed); false for a location that is not
  /// one (a damaged message).
  bool located(const Location& at) {
    if (at.id >= where_.size() || at.rank >= paths_.size() || known_[at.id]) return false;
    where_[at.id] = at;
    known_[at.id] = 1;
    return true;
  }
  /// Copies every tile that is ready.
  Status copy_ready() {
    while (next_ < where_.size() && known_[next_]) {
      const Location& at = where_[next_];
      std::unique_ptr<SpoolReader>& reader = readers_[at.rank];
      if (!reader) {
        reader = std::make_unique<SpoolReader>();
        TECM_RETURN_IF_ERROR(reader->open(paths_[at.rank]));
      }
      const auto t0 = std::chrono::steady_clock::now();
      TECM_RETURN_IF_ERROR(reader->read(at.offset, at.size, at.id, tile_));
      const auto t1 = std::chrono::steady_clock::now();
      TECM_RETURN_IF_ERROR(writer_.add_tile(tile_.id, tile_.core, tile_.skipped, tile_.part));
      reading_ += std::chrono::duration<double>(t1 - t0).count();
      writing_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      ++next_;
    }
    return {};
  }
  /// Every tile copied, or the first that never came.
  Status complete() const {
    if (next_ == where_.size()) return {};
    return Status::internal(fmt::format("distributed build: tile {} was never reported written", next_));
  }
  double reading() const { return reading_; }
  double writing() const { return writing_; }

 private:
  TileMajorWriter& writer_;
  std::vector<Location> where_;
  std::vector<char> known_;
  std::vector<std::string> paths_;
  std::vector<std::unique_ptr<SpoolReader>> readers_;
  SpooledTile tile_;
  std::uint32_t next_ = 0;
  double reading_ = 0, writing_ = 0;
};

/// Rank 0's side of steps 2 and 3: the other ranks' progress, their tiles'
/// places in their spools, their results.
class Coordinator {
 public:
  Coordinator(Comm& comm, BuildContext& bc, std::uint64_t tiles, PartCopier& copier)
      : comm_(comm), bc_(bc), tiles_(tiles), copier_(copier) {
    done_.assign(static_cast<std::size_t>(comm.size()), 0);
    done_[0] = 1;
  }
  /// Rank 0's own tile is in its spool.
  void located(const Location& at) {
    if (!copier_.located(at)) fail(Status::internal("distributed build: a tile of rank 0 located twice"));
    copy();
  }
  /// Handles what has arrived; true once some rank failed.
  bool poll() {
    int from = 0;
    std::string bytes;
    while (comm_.poll(kControl, from, bytes)) handle(from, bytes);
    return !failure_.ok();
  }
  /// Rank 0's own result; waits for every rank's (copying their parts as
  /// they come), then tells them all whether to go on.
  Status finish(const Status& mine) {
    if (!mine.ok()) fail(mine);
    while (std::count(done_.begin(), done_.end(), 0) > 0) {
      int from = Comm::kAnyRank;
      std::string bytes;
      comm_.receive(from, kControl, bytes);
      handle(from, bytes);
    }
    if (failure_.ok()) failure_ = copier_.complete();
    ByteWriter w;
    put_status(w, failure_);
    comm_.broadcast(0, w.bytes());
    return failure_;
  }

 private:
  void copy() {
    if (!failure_.ok()) return;
    if (Status s = copier_.copy_ready(); !s.ok()) fail(std::move(s));
  }
  void handle(int from, const std::string& bytes) {
    ByteReader r(bytes);
    Control kind{};
    std::uint64_t tiles = 0;
    std::vector<Location> places;
    std::uint8_t aborted = 0;
    if (from <= 0 || from >= comm_.size() || !r.get(kind) || !r.get(tiles) || !r.get_vector(places)) {
      fail(Status::internal(fmt::format("distributed build: a damaged message from rank {}", from)));
      return;
    }
    bc_.advance(tiles_, tiles);
    for (const Location& at : places)
      if (at.rank != static_cast<std::uint32_t>(from) || !copier_.located(at))
        fail(Status::internal(fmt::format("distributed build: rank {} sent a tile's place that is none", from)));
    copy();
    if (kind != Control::done) return;
    done_[static_cast<std::size_t>(from)] = 1;
    Status s = r.get(aborted) ? get_status(r) : Status::internal("distributed build: a damaged done message");
    if (!s.ok() && !aborted) fail(std::move(s));
  }
  /// Keeps the first failure and tells every rank still at work to stop.
  void fail(Status s) {
    if (!failure_.ok()) return;
    failure_ = std::move(s);
    for (int r = 1; r < comm_.size(); ++r)
      if (!done_[static_cast<std::size_t>(r)]) comm_.send(r, kAbort, {});
  }

  Comm& comm_;
  BuildContext& bc_;
  std::uint64_t tiles_;
  PartCopier& copier_;
  std::vector<char> done_;
  Status failure_;
};

/// A rank's tiles through the pipeline (step 2), then step 3.  `copier`:
/// rank 0's (null elsewhere).
Status run_share(Comm& comm, const std::vector<std::uint32_t>& mine, stages::TileStage& ts, TileSpool& spool,
                 PortalMerge& merge, Gathered& g, BuildContext& bc, BuildResult& out, std::uint64_t count,
                 PartCopier* copier, double& busy) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<Coordinator> coord;
  if (copier) coord.emplace(comm, bc, count, *copier);
  Status failure;
  bool aborted = false;
  std::uint64_t unreported = 0;
  std::vector<Location> unsent;
  auto last_report = std::chrono::steady_clock::now();
  // Progress and the places of the tiles spooled since the last message.
  auto message = [&](Control kind) {
    ByteWriter w;
    w.put(kind);
    w.put(unreported);
    w.put_vector(unsent);
    unreported = 0;
    unsent.clear();
    return w;
  };
  // Keeps a built tile; false to stop.
  auto keep = [&](TileOutput& o, Status s) {
    Location at{o.id, static_cast<std::uint32_t>(comm.rank())};
    if (s.ok()) s = spool.append(o.id, o.core, o.skipped, o, at.offset, at.size);
    if (s.ok() && coord) s = spool.flush();  // rank 0 copies it from there
    if (!s.ok()) {
      failure = std::move(s);
      return false;
    }
    merge.add(o.id, o.core, o);
    BuildResult row;  // summarize_tile's row and phase seconds
    stages::summarize_tile(ts.ctx.grid, o, row, g.phase_seconds);
    g.records.push_back({o.id, row.tiles.front(), o.skipped});
    if (o.fallback && o.id < g.first_fallback) {
      g.first_fallback = o.id;
      g.fallback_reason = row.fallback_reason;
    }
    if (coord) {
      coord->located(at);
      return !coord->poll();
    }
    ++unreported;
    unsent.push_back(at);
    int from = 0;
    std::string bytes;
    if (comm.poll(kAbort, from, bytes)) aborted = true;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report > std::chrono::milliseconds(250)) {
      if (Status f = spool.flush(); !f.ok()) {  // rank 0 reads what it is told of
        failure = std::move(f);
        return false;
      }
      comm.send(0, kControl, message(Control::progress).bytes());
      last_report = now;
    }
    return !aborted;
  };
  stages::stream_tiles(
      ts.ctx, mine, out.threads,
      [&] {
        if (coord) bc.advance(count);
      },
      keep);
  busy = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (failure.ok()) failure = spool.close();
  if (!failure.ok()) unsent.clear();  // not flushed: rank 0 must not read them
  if (coord) return coord->finish(failure);
  ByteWriter w = message(Control::done);
  w.put<std::uint8_t>(aborted);
  put_status(w, failure);
  comm.send(0, kControl, w.bytes());
  std::string decision;
  comm.broadcast(0, decision);
  int from = 0;
  std::string ignored;
  while (comm.poll(kAbort, from, ignored)) {  // an abort sent after this rank was done
  }
  ByteReader r(decision);
  return get_status(r);
}

/// Step 4: the records of every rank end on rank 0.
Status gather(Comm& comm, PortalMerge& merge, Gathered& g) {
  const int rank = comm.rank(), ranks = comm.size();
  Status status;
  for (int step = 1; step < ranks; step *= 2) {
    if (rank % (2 * step) == step) {
      comm.send(rank - step, kGather, g.pack(merge));
      return {};
    }
    if (rank % (2 * step) == 0 && rank + step < ranks) {
      int from = rank + step;
      std::string bytes;
      comm.receive(from, kGather, bytes);
      // Keep receiving what the tree sends even after a failure: no rank may wait forever.
      if (status.ok()) status = g.unpack(bytes, merge);
      // The sender's row counts the message that carried it (and its length).
      for (Gathered::Rank& r : g.ranks)
        if (r.rank == static_cast<std::uint32_t>(from)) r.summary.bytes_sent += bytes.size() + sizeof(std::uint64_t);
    }
  }
  return status;
}

/// The spools' names, by rank, on rank 0 (collective; elsewhere empty).
std::vector<std::string> spool_names(Comm& comm, const TileSpool& spool) {
  if (comm.rank() != 0) {
    comm.send(0, kSpool, spool.path());
    return {};
  }
  std::vector<std::string> names{spool.path()};
  for (int r = 1; r < comm.size(); ++r) {
    int from = r;
    std::string name;
    comm.receive(from, kSpool, name);
    names.push_back(std::move(name));
  }
  return names;
}

}  // namespace

Status agree(Comm& comm, const Status& mine) {
  if (comm.size() == 1) return mine;
  ByteWriter w;
  if (comm.rank() == 0) {
    Status first = mine;
    for (int r = 1; r < comm.size(); ++r) {
      int from = r;
      std::string bytes;
      comm.receive(from, kAgree, bytes);
      ByteReader rd(bytes);
      Status s = get_status(rd);
      if (first.ok() && !s.ok()) first = std::move(s);
    }
    put_status(w, first);
    comm.broadcast(0, w.bytes());
    return first;
  }
  put_status(w, mine);
  comm.send(0, kAgree, w.bytes());
  std::string decision;
  comm.broadcast(0, decision);
  ByteReader rd(decision);
  return get_status(rd);
}

Status broadcast_sites(Comm& comm, Sites& sites) {
  std::string bytes;
  if (comm.rank() == 0) {
    ByteWriter w;
    w.put(sites.grid);
    w.put_vector(sites.points.packed());
    w.put_vector(sites.segments);
    w.put_vector(sites.isolated);
    bytes = std::move(w.bytes());
  }
  comm.broadcast(0, bytes);
  if (comm.rank() == 0) return {};
  ByteReader r(bytes);
  if (!r.get(sites.grid) || !r.get_vector(sites.points.packed()) || !r.get_vector(sites.segments) ||
      !r.get_vector(sites.isolated) || !r.done())
    return Status::internal("distributed build: damaged sites from rank 0");
  if (const std::string bad = sites.validate(); !bad.empty())
    return Status::internal("distributed build: rank 0's sites: " + bad);
  return {};
}

std::vector<std::uint64_t> sum_on_rank0(Comm& comm, std::vector<std::uint64_t> counts) {
  if (comm.rank() != 0) {
    ByteWriter w;
    w.put_vector(counts);
    comm.send(0, kAgree, w.bytes());
    return counts;
  }
  for (int r = 1; r < comm.size(); ++r) {
    int from = r;
    std::string bytes;
    comm.receive(from, kAgree, bytes);
    ByteReader rd(bytes);
    std::vector<std::uint64_t> theirs;
    if (!rd.get_vector(theirs) || theirs.size() != counts.size()) continue;  // a count lost, never a hang
    for (std::size_t k = 0; k < counts.size(); ++k) counts[k] += theirs[k];
  }
  return counts;
}

Status injected_tile_failure(std::uint32_t id, const std::string& tile) {
  return Status::bad_input(fmt::format("{} (id {}): a failure planted by TECM_TEST_FAIL_TILE", tile, id));
}

namespace stages {

Status tiled_distributed(Comm& comm, const Backend& backend, const BuildOptions& options, const TileGrid& grid,
                         std::int64_t halo, bool one_tile, BuildContext& bc, BuildResult& out,
                         const TileMajorOutput& output) {
  const Sites& sites = out.sites;
  const std::uint64_t count = grid.count();
  const bool lead = comm.rank() == 0;
  std::vector<std::uint32_t> mine;
  {
    const std::vector<std::uint32_t> order = grid.morton_order();
    const std::vector<int> owner = share_tiles(sites, grid, order, comm.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      if (owner[k] == comm.rank()) mine.push_back(order[k]);
    // In id order, the order rank 0 writes them in: each rank's first tiles
    // can be copied while it builds the rest.
    std::sort(mine.begin(), mine.end());
  }
  TileSpool spool(output.path, comm.rank());
  // Rank 0 writes the file as the tiles come; its writer exists from the start.
  std::optional<TileMajorWriter> writer;
  Status opened = spool.open();
  if (lead && opened.ok()) {
    writer.emplace(output.path, output.h5, output.file);
    opened = writer->open(sites, stages::file_info(sites, options, output, grid, halo, one_tile),
                          {grid.ox, grid.oy, grid.size, grid.nx, grid.ny});
  }
  TECM_RETURN_IF_ERROR(agree(comm, opened));
  std::optional<PartCopier> copier;
  if (std::vector<std::string> names = spool_names(comm, spool); lead) copier.emplace(*writer, count, std::move(names));
  PortalMerge merge(grid);
  Gathered g;
  Status status;
  {
    const BuildContext::Stage stage(bc, "tiles");
    stages::TileStage ts(sites, backend, options, grid, halo);  // not const: the tiles teach its halo hint
    RankSummary me;
    status = run_share(comm, mine, ts, spool, merge, g, bc, out, count, copier ? &*copier : nullptr, me.tile_seconds);
    me.tiles = static_cast<std::uint32_t>(mine.size());
    for (const TileRecord& r : g.records) me.sites += r.summary.sites;
    me.spool_bytes = spool.bytes();
    me.bytes_sent = comm.bytes_sent();
    me.peak_rss_mib = peak_rss_mib();
    g.ranks.push_back({static_cast<std::uint32_t>(comm.rank()), me});
  }
  TECM_RETURN_IF_ERROR(status);  // every rank has the same decision
  release_free_memory();
  status = gather(comm, merge, g);
  if (lead && status.ok()) {
    const BuildContext::Stage stage(bc, "merge");
    status = merge.finish();
    if (status.ok())
      status = writer->finish([&](std::uint32_t id) -> const std::vector<Portal>& { return merge.portals(id); });
  }
  TECM_RETURN_IF_ERROR(agree(comm, status));
  if (!lead) return {};
  std::sort(g.records.begin(), g.records.end(), [](const TileRecord& a, const TileRecord& b) { return a.id < b.id; });
  for (const TileRecord& r : g.records) {
    out.tiles.push_back(r.summary);
    out.skipped_tiles += r.skipped;
    out.fallback_tiles += r.summary.fallback;
  }
  if (out.fallback_tiles) out.fallback_reason = g.fallback_reason;
  bc.add_time("write/spool", copier->reading());
  bc.add_time("write/file", copier->writing());
  stages::add_phase_times(g.phase_seconds, bc);
  stages::warn_if_most_grew(grid, sites.grid.step, bc, out);
  std::sort(g.ranks.begin(), g.ranks.end(), [](const auto& a, const auto& b) { return a.rank < b.rank; });
  for (const Gathered::Rank& r : g.ranks) {
    out.ranks.push_back(r.summary);
    out.exchanged_bytes += r.summary.bytes_sent;
  }
  out.seam_points = merge.seam_points();
  out.tile_major = true;
  out.streamed = {writer->nodes(), writer->vertices(), writer->fragments(), writer->portals()};
  return {};
}

}  // namespace stages
}  // namespace tecm
