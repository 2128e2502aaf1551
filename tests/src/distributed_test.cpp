// The distributed tile-major build (src/pipeline/distributed.h) without MPI:
// ranks are threads of this process talking through an in-memory Comm, so
// the protocol (shares, spools, control messages, the merge tree, rank 0's
// write) is tested wherever the suite runs, sanitizers included; the MPI
// binary itself is tests/tools/mpi_test.py's.  Also the pieces: the byte
// reader, the spool's records (damaged ones refused), the portal records'
// pack and unpack.
#include <gtest/gtest.h>

#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <thread>

#include "tests/test_util.h"
#include "tiled_ecm/merge/portals.h"
#include "tiled_ecm/src/bytes.h"
#include "tiled_ecm/src/pipeline/distributed.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tiled_ecm/src/pipeline/tile_spool.h"

namespace tecm {
namespace {

/// Mailboxes shared by the thread ranks: FIFO per receiver, so messages of
/// one sender and tag arrive in order, as MPI's do.
class Hub {
 public:
  explicit Hub(int ranks) : boxes_(static_cast<std::size_t>(ranks)) {}
  struct Message {
    int from, tag;
    std::string bytes;
  };
  void post(int to, Message m) {
    std::lock_guard lock(m_);
    boxes_[static_cast<std::size_t>(to)].push_back(std::move(m));
    cv_.notify_all();
  }
  /// The first message for `to` of `tag` (from `from`, or any), waiting if `wait`.
  bool take(int to, int from, int tag, bool wait, Message& out) {
    std::unique_lock lock(m_);
    for (;;) {
      auto& box = boxes_[static_cast<std::size_t>(to)];
      for (auto it = box.begin(); it != box.end(); ++it)
        if (it->tag == tag && (from == Comm::kAnyRank || it->from == from)) {
          out = std::move(*it);
          box.erase(it);
          return true;
        }
      if (!wait) return false;
      cv_.wait(lock);
    }
  }
  /// The root's bytes of broadcast number `seq` (each rank counts its own).
  void publish(std::uint64_t seq, const std::string& bytes) {
    std::lock_guard lock(m_);
    casts_[seq] = bytes;
    cv_.notify_all();
  }
  std::string await(std::uint64_t seq) {
    std::unique_lock lock(m_);
    cv_.wait(lock, [&] { return casts_.count(seq) > 0; });
    return casts_[seq];
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<std::deque<Message>> boxes_;
  std::map<std::uint64_t, std::string> casts_;
};

class ThreadComm final : public Comm {
 public:
  ThreadComm(Hub& hub, int rank, int size) : hub_(hub), rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void send(int to, int tag, std::string_view bytes) override {
    sent_ += bytes.size();
    hub_.post(to, {rank_, tag, std::string(bytes)});
  }
  bool poll(int tag, int& from, std::string& bytes) override {
    Hub::Message m;
    if (!hub_.take(rank_, kAnyRank, tag, false, m)) return false;
    from = m.from;
    bytes = std::move(m.bytes);
    return true;
  }
  void receive(int& from, int tag, std::string& bytes) override {
    Hub::Message m;
    hub_.take(rank_, from, tag, true, m);
    from = m.from;
    bytes = std::move(m.bytes);
  }
  void broadcast(int root, std::string& bytes) override {
    const std::uint64_t seq = casts_++;
    if (rank_ == root) {
      hub_.publish(seq, bytes);
      sent_ += bytes.size() * static_cast<std::uint64_t>(size_ - 1);
    } else {
      bytes = hub_.await(seq);
    }
  }
  std::uint64_t bytes_sent() const override { return sent_; }
  [[noreturn]] void abort(int) override { std::abort(); }

 private:
  Hub& hub_;
  int rank_, size_;
  std::uint64_t sent_ = 0, casts_ = 0;
};

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// Runs the tile-major build of `scene` on `ranks` thread ranks into `path`;
/// every rank's status and rank 0's result.
std::vector<Status> build_on_ranks(const Scene& scene, double tile, int ranks, const std::string& path,
                                   BuildResult& rank0, bool broadcast = false) {
  Hub hub(ranks);
  std::vector<Status> status(static_cast<std::size_t>(ranks));
  std::vector<BuildResult> results(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r)
    threads.emplace_back([&, r] {
      ThreadComm comm(hub, r, ranks);
      BuildOptions o;
      o.tile = tile;
      o.threads = 1;
      o.comm = &comm;
      o.broadcast_sites = broadcast;
      // Broadcasting, only rank 0 has the scene.
      status[static_cast<std::size_t>(r)] =
          build_tile_major(broadcast && r > 0 ? Scene{} : scene, o, {path, {}, "scene.pri", "boost", tile},
                           results[static_cast<std::size_t>(r)]);
    });
  for (std::thread& t : threads) t.join();
  rank0 = std::move(results[0]);
  return status;
}

/// No file but `keep` is left in `dir` (no temporary, no spool).
void expect_only(const test::TempDir& dir, const std::vector<std::string>& keep) {
  std::vector<std::string> names = dir.entries();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, keep);
}

TEST(Distributed, EveryFamilyOnThreadRanksIsBitwiseTheOneProcessFile) {
  for (const gen::GenConfig& c : test::tiling_families()) {
    const Scene scene = test::generated(c);
    BuildOptions probe;
    BuildResult pr;
    test::TempDir dir;
    ASSERT_TRUE(build_tile_major(scene, probe, {dir.file("probe.ecm.h5"), {}, "scene.pri", "boost", 0}, pr).ok());
    const IBox b = pr.tiles.empty() ? IBox{} : pr.tiles.front().core;
    const double extent = static_cast<double>(std::max(b.width(), b.height())) * pr.sites.grid.step;
    const double tile = extent / 3.7;
    BuildOptions one;
    one.tile = tile;
    one.threads = 2;
    BuildResult r1;
    ASSERT_TRUE(build_tile_major(scene, one, {dir.file("one.ecm.h5"), {}, "scene.pri", "boost", tile}, r1).ok());
    for (int ranks : {2, 3}) {
      BuildResult r;
      const auto status = build_on_ranks(scene, tile, ranks, dir.file("d.ecm.h5"), r);
      for (const Status& s : status) ASSERT_TRUE(s.ok()) << gen::describe(c) << ": " << s.to_string();
      EXPECT_EQ(file_bytes(dir.file("one.ecm.h5")), file_bytes(dir.file("d.ecm.h5")))
          << gen::describe(c) << ", " << ranks << " ranks";
      ASSERT_EQ(r.ranks.size(), static_cast<std::size_t>(ranks));
      std::uint64_t tiles = 0;
      for (const RankSummary& q : r.ranks) tiles += q.tiles;
      EXPECT_EQ(tiles, r1.tiles.size());
      EXPECT_EQ(r.tiles.size(), r1.tiles.size());
      EXPECT_EQ(r.seam_points, r1.seam_points);
      // Every rank's diagrams are counted (how many windows a tile tries
      // depends on the halo learned from the tiles before it: not a count to match).
      std::uint64_t built = 0;
      for (const TileSummary& t : r.tiles) built += t.iterations > 0;
      EXPECT_GE(r.diagrams_validated, built) << gen::describe(c);
      std::filesystem::remove(dir.file("d.ecm.h5"));
    }
    BuildResult rb;  // rank 0 reads alone and broadcasts the sites
    for (const Status& s : build_on_ranks(scene, tile, 2, dir.file("b.ecm.h5"), rb, true))
      ASSERT_TRUE(s.ok()) << gen::describe(c) << ": " << s.to_string();
    EXPECT_EQ(file_bytes(dir.file("one.ecm.h5")), file_bytes(dir.file("b.ecm.h5"))) << gen::describe(c);
    std::filesystem::remove(dir.file("b.ecm.h5"));
    expect_only(dir, {"one.ecm.h5", "probe.ecm.h5"});
  }
}

TEST(Distributed, AFailingTileOnAnyRankStopsEveryRankWithItsMessage) {
  gen::GenConfig c = test::config(gen::Family::city, 400, 5);
  const Scene scene = test::generated(c);
  test::TempDir dir;
  {
    std::ofstream old(dir.file("d.ecm.h5"));
    old << "an older output";
  }
  for (const char* tile : {"0", "5", "29"}) {
    ::setenv("TECM_TEST_FAIL_TILE", tile, 1);
    BuildResult r;
    const auto status = build_on_ranks(scene, 100, 3, dir.file("d.ecm.h5"), r);
    ::unsetenv("TECM_TEST_FAIL_TILE");
    for (const Status& s : status) {
      EXPECT_EQ(s.code(), StatusCode::bad_input) << tile << ": " << s.to_string();
      EXPECT_NE(s.message().find(std::string("(id ") + tile + "): a failure planted"), std::string::npos)
          << s.message();
    }
    EXPECT_EQ(file_bytes(dir.file("d.ecm.h5")), "an older output");
    expect_only(dir, {"d.ecm.h5"});
  }
}

TEST(Distributed, AgreeGivesTheLowestFailingRanksStatusEverywhere) {
  constexpr int kRanks = 4;
  Hub hub(kRanks);
  std::vector<Status> got(kRanks);
  std::vector<std::thread> threads;
  for (int r = 0; r < kRanks; ++r)
    threads.emplace_back([&, r] {
      ThreadComm comm(hub, r, kRanks);
      const Status mine = r == 2   ? Status::io_error("rank two", SourceLocation{"f.pri", 3, 4})
                          : r == 3 ? Status::internal("rank three")
                                   : Status{};
      got[static_cast<std::size_t>(r)] = agree(comm, mine);
    });
  for (std::thread& t : threads) t.join();
  for (const Status& s : got) {
    EXPECT_EQ(s.code(), StatusCode::io_error);
    EXPECT_EQ(s.message(), "rank two");
    EXPECT_EQ(s.where().file, "f.pri");
    EXPECT_EQ(s.where().line, 3u);
  }
}

TEST(Distributed, ByteReaderNeverReadsPastItsEnd) {
  ByteWriter w;
  w.put<std::uint32_t>(7);
  w.put_vector(std::vector<std::uint64_t>{1, 2, 3});
  const std::string bytes = w.bytes();
  {
    ByteReader r(bytes);
    std::uint32_t a = 0;
    std::vector<std::uint64_t> v;
    EXPECT_TRUE(r.get(a) && r.get_vector(v) && r.done());
    EXPECT_EQ(v, (std::vector<std::uint64_t>{1, 2, 3}));
  }
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {  // every truncation fails
    ByteReader r(std::string_view(bytes).substr(0, cut));
    std::uint32_t a = 0;
    std::vector<std::uint64_t> v;
    EXPECT_FALSE(r.get(a) && r.get_vector(v) && r.done()) << cut;
  }
  std::string huge = bytes;
  const std::uint64_t claim = ~std::uint64_t{0} / 2;  // a count far beyond the bytes
  std::memcpy(huge.data() + 4, &claim, sizeof claim);
  ByteReader r(huge);
  std::uint32_t a = 0;
  std::vector<std::uint64_t> v;
  EXPECT_TRUE(r.get(a));
  EXPECT_FALSE(r.get_vector(v));
}

TilePart small_part() {
  TilePart p;
  const SiteId k0[] = {2, 5, 8}, k1[] = {3, 9, 11};
  p.owned.add_node(k0, {1.5L, 2.25L});
  p.owned.add_node(k1, {4.0L, -1.0L});
  p.degree = {3, 1};
  const SiteId k2[] = {1, 4, 6};
  p.refs.add_node(k2, {0.0L, 7.0L});
  p.seams.push_back({SeamKey{2, 5, 0, 0, 0, 10}, {10.0L, 3.5L}});
  p.fragments.push_back({{{FragmentEnd::owned, 0}, {FragmentEnd::owned, 1}}, 2, 5});
  p.fragments.push_back({{{FragmentEnd::owned, 0}, {FragmentEnd::seam, 0}}, 5, 8});
  p.fragments.push_back({{{FragmentEnd::ref, 0}, {FragmentEnd::owned, 1}}, 3, 9});
  return p;
}

TEST(Distributed, SpoolRecordsReadBackAndDamagedOnesAreRefused) {
  test::TempDir dir;
  TileSpool spool(dir.file("out.ecm.h5"), 1);
  ASSERT_TRUE(spool.open().ok());
  const TilePart part = small_part();
  std::uint64_t o0 = 0, s0 = 0, o1 = 0, s1 = 0;
  ASSERT_TRUE(spool.append(4, IBox{0, 0, 10, 10}, false, part, o0, s0).ok());
  ASSERT_TRUE(spool.append(9, IBox{10, 0, 20, 10}, true, TilePart{}, o1, s1).ok());
  ASSERT_TRUE(spool.close().ok());
  const std::string path = spool.path();
  {
    SpoolReader reader;
    ASSERT_TRUE(reader.open(path).ok());
    SpooledTile t;
    ASSERT_TRUE(reader.read(o0, s0, 4, t).ok());
    EXPECT_EQ(t.core.x1, 10);
    EXPECT_FALSE(t.skipped);
    ASSERT_EQ(t.part.owned.nodes.size(), 2u);
    EXPECT_EQ(t.part.owned.nodes[1].q.y, -1.0L);
    EXPECT_EQ(t.part.owned.key_sites, part.owned.key_sites);
    EXPECT_EQ(t.part.degree, part.degree);
    EXPECT_EQ(t.part.seams.size(), 1u);
    EXPECT_EQ(t.part.seams[0].key, part.seams[0].key);
    EXPECT_EQ(t.part.fragments.size(), 3u);
    EXPECT_EQ(t.part.fragments[2].end[0], part.fragments[2].end[0]);
    ASSERT_TRUE(reader.read(o1, s1, 9, t).ok());
    EXPECT_TRUE(t.skipped);
    // Another tile's offset, a size past the end, a record cut short.
    EXPECT_EQ(reader.read(o0, s0, 5, t).code(), StatusCode::io_error);
    EXPECT_EQ(reader.read(o1, s1 + 100, 9, t).code(), StatusCode::io_error);
    EXPECT_EQ(reader.read(o0, s0 - 1, 4, t).code(), StatusCode::io_error);
  }
  // A fragment end out of range (a flipped byte in its index) is refused.
  TilePart bad = part;
  bad.fragments[1].end[1].index = 7;  // no seam 7
  TileSpool other(dir.file("bad.ecm.h5"), 0);
  ASSERT_TRUE(other.open().ok());
  std::uint64_t ob = 0, sb = 0;
  ASSERT_TRUE(other.append(4, IBox{0, 0, 10, 10}, false, bad, ob, sb).ok());
  ASSERT_TRUE(other.close().ok());
  SpoolReader reader;
  ASSERT_TRUE(reader.open(other.path()).ok());
  SpooledTile t;
  const Status s = reader.read(ob, sb, 4, t);
  EXPECT_EQ(s.code(), StatusCode::io_error);
  EXPECT_NE(s.message().find("damaged"), std::string::npos) << s.message();
  EXPECT_EQ(s.where().file, other.path());
  SpoolReader missing;
  EXPECT_EQ(missing.open(dir.file("nowhere")).code(), StatusCode::io_error);
}

TEST(Distributed, PackedPortalRecordsMergeAsIfAddedInOnePlace) {
  // Two tiles side by side whose fragments cross the seam x = 10 at one
  // seam point: merged in one PortalMerge, or each in its own and the one
  // packed into the other, the links are the same.
  TileGrid grid;
  grid.size = 10;
  grid.nx = 2;
  grid.ny = 1;
  auto part_of = [](SiteId a, SiteId b, LPoint node, LPoint seam) {
    TilePart p;
    const SiteId key[] = {a, b, 20};
    p.owned.add_node(key, node);
    p.degree = {1};
    p.seams.push_back({SeamKey{a, b, 0, 0, 0, 10}, seam});
    p.fragments.push_back({{{FragmentEnd::owned, 0}, {FragmentEnd::seam, 0}}, a, b});
    return p;
  };
  const TilePart left = part_of(2, 5, {5.0L, 5.0L}, {10.0L, 5.5L});
  const TilePart right = part_of(2, 5, {15.0L, 6.0L}, {10.0L, 5.5L});
  PortalMerge together(grid), a(grid), b(grid);
  together.add(0, grid.core(0, 0), left);
  together.add(1, grid.core(1, 0), right);
  ASSERT_TRUE(together.finish().ok());
  a.add(0, grid.core(0, 0), left);
  b.add(1, grid.core(1, 0), right);
  ASSERT_TRUE(a.unpack(b.pack()).ok());
  ASSERT_TRUE(a.finish().ok());
  EXPECT_EQ(a.seam_points(), 1u);
  for (std::uint32_t id : {0u, 1u}) {
    ASSERT_EQ(a.portals(id).size(), together.portals(id).size());
    EXPECT_EQ(a.portals(id)[0].link_tile, together.portals(id)[0].link_tile);
    EXPECT_EQ(a.portals(id)[0].link_index, together.portals(id)[0].link_index);
  }
  EXPECT_EQ(a.portals(0)[0].link_tile, 1u);
  // The same tile twice, another grid, or cut bytes: refused.
  PortalMerge c(grid);
  c.add(1, grid.core(1, 0), right);
  EXPECT_FALSE(c.unpack(b.pack()).ok());
  TileGrid other = grid;
  other.nx = 3;
  PortalMerge d(other);
  EXPECT_FALSE(d.unpack(b.pack()).ok());
  const std::string packed = b.pack();
  for (std::size_t cut = 0; cut < packed.size(); cut += 7) {
    PortalMerge e(grid);
    EXPECT_FALSE(e.unpack(std::string_view(packed).substr(0, cut)).ok()) << cut;
  }
}

}  // namespace
}  // namespace tecm
