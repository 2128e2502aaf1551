// Detour's answers to the queries of benchmarks/path_queries.sh, to set
// beside `tiled_ecm path --shortest` (issue 19).  From an .ecm.h5 file's
// obstacles it builds a tiled Recast navmesh (Debian's librecast-dev): a
// ground plane over the obstacles' box, every obstacle segment a wall 4 units
// high, the given cell size and agent radius, 256-cell tiles, on `threads`
// threads; then for each query findNearestPoly + findPath + findStraightPath,
// the queries spread over the threads (one dtNavMeshQuery each).
//
//   build/benchmarks/detour_paths FILE.ecm.h5 QUERIES.txt RADIUS CELL [THREADS] > lengths.txt
//
// QUERIES.txt: "X0 Y0 X1 Y1" per line.  Prints one line per query: the
// straight path's length, or "none" (no polygon near an end, or only a
// partial path).  On stderr: the build's seconds, tiles and polygons, the
// peak RSS, and queries per second.
#include <recastnavigation/DetourNavMesh.h>
#include <recastnavigation/DetourNavMeshBuilder.h>
#include <recastnavigation/DetourNavMeshQuery.h>
#include <recastnavigation/Recast.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/memory.h"

namespace {

constexpr int kTileCells = 256;
constexpr float kWall = 4, kAgentHeight = 2, kAgentClimb = 0.4f;

struct Mesh {
  std::vector<float> verts;  ///< x, y (up), z
  std::vector<int> tris;
  int vertex(float x, float y, float z) {
    verts.insert(verts.end(), {x, y, z});
    return static_cast<int>(verts.size() / 3 - 1);
  }
};

/// One tile's navmesh data (dtCreateNavMeshData), or empty.
struct TileData {
  unsigned char* data = nullptr;
  int size = 0;
};

TileData build_tile(const tecm::EcmFile& f, const std::vector<std::uint32_t>& segs, int tx, int ty, const float* orig,
                    float cs, float radius) {
  rcConfig cfg{};
  cfg.cs = cs;
  cfg.ch = cs / 2;
  cfg.walkableSlopeAngle = 45;
  cfg.walkableHeight = static_cast<int>(std::ceil(kAgentHeight / cfg.ch));
  cfg.walkableClimb = static_cast<int>(std::floor(kAgentClimb / cfg.ch));
  cfg.walkableRadius = static_cast<int>(std::ceil(radius / cs));
  cfg.maxEdgeLen = static_cast<int>(12 / cs);
  cfg.maxSimplificationError = 1.3f;
  cfg.minRegionArea = 8 * 8;
  cfg.mergeRegionArea = 20 * 20;
  cfg.maxVertsPerPoly = 6;
  cfg.tileSize = kTileCells;
  cfg.borderSize = cfg.walkableRadius + 3;
  cfg.width = cfg.height = kTileCells + 2 * cfg.borderSize;
  cfg.detailSampleDist = cs * 6;
  cfg.detailSampleMaxError = cfg.ch;
  const float side = kTileCells * cs, border = static_cast<float>(cfg.borderSize) * cs;
  cfg.bmin[0] = orig[0] + static_cast<float>(tx) * side - border;
  cfg.bmin[1] = -1;
  cfg.bmin[2] = orig[2] + static_cast<float>(ty) * side - border;
  cfg.bmax[0] = orig[0] + static_cast<float>(tx + 1) * side + border;
  cfg.bmax[1] = kWall + 1;
  cfg.bmax[2] = orig[2] + static_cast<float>(ty + 1) * side + border;
  // The ground under the tile (facing up), and the walls that meet it.
  Mesh m;
  const int a = m.vertex(cfg.bmin[0], 0, cfg.bmin[2]), b = m.vertex(cfg.bmin[0], 0, cfg.bmax[2]),
            c = m.vertex(cfg.bmax[0], 0, cfg.bmin[2]), d = m.vertex(cfg.bmax[0], 0, cfg.bmax[2]);
  m.tris.insert(m.tris.end(), {a, b, c, c, b, d});
  for (const std::uint32_t k : segs) {
    const tecm::Vec2 p = f.site_points[f.segment_ends[2 * k]], q = f.site_points[f.segment_ends[2 * k + 1]];
    const auto px = static_cast<float>(p.x), pz = static_cast<float>(p.y), qx = static_cast<float>(q.x),
               qz = static_cast<float>(q.y);
    const int v0 = m.vertex(px, 0, pz), v1 = m.vertex(qx, 0, qz), v2 = m.vertex(qx, kWall, qz),
              v3 = m.vertex(px, kWall, pz);
    m.tris.insert(m.tris.end(), {v0, v1, v2, v0, v2, v3});
  }
  rcContext ctx(false);
  const int nv = static_cast<int>(m.verts.size() / 3), nt = static_cast<int>(m.tris.size() / 3);
  std::vector<unsigned char> areas(static_cast<std::size_t>(nt), 0);
  rcMarkWalkableTriangles(&ctx, cfg.walkableSlopeAngle, m.verts.data(), nv, m.tris.data(), nt, areas.data());
  std::unique_ptr<rcHeightfield, void (*)(rcHeightfield*)> hf(rcAllocHeightfield(), rcFreeHeightField);
  if (!rcCreateHeightfield(&ctx, *hf, cfg.width, cfg.height, cfg.bmin, cfg.bmax, cfg.cs, cfg.ch) ||
      !rcRasterizeTriangles(&ctx, m.verts.data(), nv, m.tris.data(), areas.data(), nt, *hf, cfg.walkableClimb))
    return {};
  rcFilterLowHangingWalkableObstacles(&ctx, cfg.walkableClimb, *hf);
  rcFilterLedgeSpans(&ctx, cfg.walkableHeight, cfg.walkableClimb, *hf);
  rcFilterWalkableLowHeightSpans(&ctx, cfg.walkableHeight, *hf);
  std::unique_ptr<rcCompactHeightfield, void (*)(rcCompactHeightfield*)> chf(rcAllocCompactHeightfield(),
                                                                             rcFreeCompactHeightfield);
  if (!rcBuildCompactHeightfield(&ctx, cfg.walkableHeight, cfg.walkableClimb, *hf, *chf)) return {};
  hf.reset();
  if (cfg.walkableRadius > 0 && !rcErodeWalkableArea(&ctx, cfg.walkableRadius, *chf)) return {};
  if (!rcBuildDistanceField(&ctx, *chf) ||
      !rcBuildRegions(&ctx, *chf, cfg.borderSize, cfg.minRegionArea, cfg.mergeRegionArea))
    return {};
  std::unique_ptr<rcContourSet, void (*)(rcContourSet*)> cset(rcAllocContourSet(), rcFreeContourSet);
  if (!rcBuildContours(&ctx, *chf, cfg.maxSimplificationError, cfg.maxEdgeLen, *cset) || cset->nconts == 0) return {};
  std::unique_ptr<rcPolyMesh, void (*)(rcPolyMesh*)> pmesh(rcAllocPolyMesh(), rcFreePolyMesh);
  std::unique_ptr<rcPolyMeshDetail, void (*)(rcPolyMeshDetail*)> dmesh(rcAllocPolyMeshDetail(), rcFreePolyMeshDetail);
  if (!rcBuildPolyMesh(&ctx, *cset, cfg.maxVertsPerPoly, *pmesh) || pmesh->npolys == 0 ||
      !rcBuildPolyMeshDetail(&ctx, *pmesh, *chf, cfg.detailSampleDist, cfg.detailSampleMaxError, *dmesh))
    return {};
  for (int i = 0; i < pmesh->npolys; ++i) pmesh->flags[i] = pmesh->areas[i] == RC_WALKABLE_AREA ? 1 : 0;
  dtNavMeshCreateParams p{};
  p.verts = pmesh->verts;
  p.vertCount = pmesh->nverts;
  p.polys = pmesh->polys;
  p.polyAreas = pmesh->areas;
  p.polyFlags = pmesh->flags;
  p.polyCount = pmesh->npolys;
  p.nvp = pmesh->nvp;
  p.detailMeshes = dmesh->meshes;
  p.detailVerts = dmesh->verts;
  p.detailVertsCount = dmesh->nverts;
  p.detailTris = dmesh->tris;
  p.detailTriCount = dmesh->ntris;
  p.walkableHeight = kAgentHeight;
  p.walkableRadius = radius;
  p.walkableClimb = kAgentClimb;
  p.tileX = tx;
  p.tileY = ty;
  rcVcopy(p.bmin, pmesh->bmin);
  rcVcopy(p.bmax, pmesh->bmax);
  p.cs = cfg.cs;
  p.ch = cfg.ch;
  p.buildBvTree = true;
  TileData out;
  if (!dtCreateNavMeshData(&p, &out.data, &out.size)) return {};
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5 || argc > 6) {
    std::fprintf(stderr, "usage: detour_paths FILE.ecm.h5 QUERIES.txt RADIUS CELL [THREADS]\n");
    return 2;
  }
  tecm::EcmFile f;
  if (const tecm::Status s = tecm::read_ecm_h5(argv[1], f); !s.ok()) {
    std::fprintf(stderr, "detour_paths: %s\n", s.to_string().c_str());
    return 2;
  }
  const auto radius = static_cast<float>(std::atof(argv[3])), cs = static_cast<float>(std::atof(argv[4]));
  const int threads = argc == 6 ? std::max(1, std::atoi(argv[5])) : 1;
  if (!(cs > 0) || !(radius >= 0)) {
    std::fprintf(stderr, "detour_paths: expected RADIUS >= 0 and CELL > 0\n");
    return 2;
  }
  std::vector<float> queries;
  if (std::FILE* in = std::fopen(argv[2], "r")) {
    double v[4];
    while (std::fscanf(in, "%lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3]) == 4)
      for (const double x : v) queries.push_back(static_cast<float>(x));
    std::fclose(in);
  } else {
    std::fprintf(stderr, "detour_paths: cannot open %s\n", argv[2]);
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  // Tiles over the obstacles' box; each lists the walls within its border.
  const float orig[3] = {static_cast<float>(f.info.bbox[0]), 0, static_cast<float>(f.info.bbox[1])};
  const float side = kTileCells * cs, reach = (std::ceil(radius / cs) + 4) * cs;
  const int nx = std::max(1, static_cast<int>(std::ceil((f.info.bbox[2] - f.info.bbox[0]) / side))),
            ny = std::max(1, static_cast<int>(std::ceil((f.info.bbox[3] - f.info.bbox[1]) / side)));
  std::vector<std::vector<std::uint32_t>> walls(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  for (std::uint32_t k = 0; k < f.segment_sides.size(); ++k) {
    const tecm::Vec2 p = f.site_points[f.segment_ends[2 * k]], q = f.site_points[f.segment_ends[2 * k + 1]];
    auto cell = [&](double v, float o) { return static_cast<int>(std::floor((v - o) / side)); };
    const int x0 = std::max(0, cell(std::min(p.x, q.x) - reach, orig[0])),
              x1 = std::min(nx - 1, cell(std::max(p.x, q.x) + reach, orig[0]));
    const int y0 = std::max(0, cell(std::min(p.y, q.y) - reach, orig[2])),
              y1 = std::min(ny - 1, cell(std::max(p.y, q.y) + reach, orig[2]));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) walls[static_cast<std::size_t>(y * nx + x)].push_back(k);
  }
  std::vector<TileData> tiles(walls.size());
  std::atomic<int> next{0};
  auto work = [&] {
    for (int t; (t = next++) < nx * ny;)
      tiles[static_cast<std::size_t>(t)] =
          build_tile(f, walls[static_cast<std::size_t>(t)], t % nx, t / nx, orig, cs, radius);
  };
  {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i) pool.emplace_back(work);
    for (std::thread& th : pool) th.join();
  }
  int bits = 1;
  while ((1 << bits) < nx * ny) ++bits;
  dtNavMeshParams np{};
  rcVcopy(np.orig, orig);
  np.tileWidth = np.tileHeight = side;
  np.maxTiles = 1 << bits;
  np.maxPolys = 1 << (22 - bits);
  std::unique_ptr<dtNavMesh, void (*)(dtNavMesh*)> nav(dtAllocNavMesh(), dtFreeNavMesh);
  if (bits > 16 || dtStatusFailed(nav->init(&np))) {
    std::fprintf(stderr, "detour_paths: %d tiles do not fit Detour's 32-bit polygon references\n", nx * ny);
    return 2;
  }
  long polys = 0, used = 0;
  for (TileData& t : tiles) {
    if (!t.data) continue;
    const auto* header = reinterpret_cast<const dtMeshHeader*>(t.data);
    if (header->polyCount > np.maxPolys) {
      std::fprintf(stderr, "detour_paths: a tile of %d polygons is over the %d a reference holds\n", header->polyCount,
                   np.maxPolys);
      return 2;
    }
    polys += header->polyCount, ++used;
    if (dtStatusFailed(nav->addTile(t.data, t.size, DT_TILE_FREE_DATA, 0, nullptr))) {
      dtFree(t.data);
      std::fprintf(stderr, "detour_paths: addTile failed\n");
      return 2;
    }
  }
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The queries.
  const std::size_t count = queries.size() / 4;
  std::vector<double> lengths(count, -1);
  std::atomic<std::size_t> qnext{0};
  const auto t1 = std::chrono::steady_clock::now();
  auto ask = [&] {
    std::unique_ptr<dtNavMeshQuery, void (*)(dtNavMeshQuery*)> q(dtAllocNavMeshQuery(), dtFreeNavMeshQuery);
    if (dtStatusFailed(q->init(nav.get(), 65535))) return;
    dtQueryFilter filter;
    filter.setIncludeFlags(1);
    const float ext[3] = {2 * cs + radius, 2, 2 * cs + radius};
    constexpr int kMax = 8192;
    std::vector<dtPolyRef> path(kMax), refs(kMax);
    std::vector<float> straight(3 * kMax);
    std::vector<unsigned char> flags(kMax);
    for (std::size_t i; (i = qnext++) < count;) {
      const float s[3] = {queries[4 * i], 0, queries[4 * i + 1]}, g[3] = {queries[4 * i + 2], 0, queries[4 * i + 3]};
      dtPolyRef sr = 0, gr = 0;
      float sp[3], gp[3];
      if (dtStatusFailed(q->findNearestPoly(s, ext, &filter, &sr, sp)) || !sr ||
          dtStatusFailed(q->findNearestPoly(g, ext, &filter, &gr, gp)) || !gr)
        continue;
      int n = 0;
      const dtStatus st = q->findPath(sr, gr, sp, gp, &filter, path.data(), &n, kMax);
      if (dtStatusFailed(st) || n == 0 || path[static_cast<std::size_t>(n - 1)] != gr ||
          dtStatusDetail(st, DT_PARTIAL_RESULT))
        continue;
      int ns = 0;
      if (dtStatusFailed(
              q->findStraightPath(sp, gp, path.data(), n, straight.data(), flags.data(), refs.data(), &ns, kMax)))
        continue;
      double len = 0;
      for (int k = 1; k < ns; ++k)
        len += std::hypot(
            straight[3 * static_cast<std::size_t>(k)] - straight[3 * static_cast<std::size_t>(k - 1)],
            straight[3 * static_cast<std::size_t>(k) + 2] - straight[3 * static_cast<std::size_t>(k - 1) + 2]);
      lengths[i] = len;
    }
  };
  {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i) pool.emplace_back(ask);
    for (std::thread& th : pool) th.join();
  }
  const double query_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  for (const double l : lengths) l < 0 ? std::printf("none\n") : std::printf("%.17g\n", l);
  std::fprintf(stderr,
               "detour_paths: navmesh of %ld tiles (%d x %d), %ld polygons in %.2f s on %d threads, cell %g, radius "
               "%g; peak RSS %.0f MiB; %zu queries in %.3f s (%.0f queries/s)\n",
               used, nx, ny, polys, build_s, threads, static_cast<double>(cs), static_cast<double>(radius),
               tecm::peak_rss_mib(), count, query_s, query_s > 0 ? static_cast<double>(count) / query_s : 0.0);
  return 0;
}
