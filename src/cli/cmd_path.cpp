// `tiled_ecm path FILE.ecm.h5 --from X Y --to X Y [--radius R]`: a route for a
// disk along the ECM (query/ecm_query.h), one query or a file of them.
#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include "tiled_ecm/query/ecm_query.h"
#include "tiled_ecm/src/cli/commands.h"
#include "tiled_ecm/src/text.h"

namespace tecm::cli {
namespace {

struct PathCommand {
  std::string input;
  std::vector<double> from, to;
  double radius = 0;
  std::string format = "text";
  std::string queries;
  bool shortest = false;
  bool quiet = false;
  int threads = 0;
  int landmarks = -1;  ///< -1: 8 with --queries, none for one query
  double tile_cache_mb = 0;  ///< > 0: a tile-major file read tile by tile
};

std::string point_json(Vec2 p) { return fmt::format("[{}, {}]", format_double(p.x), format_double(p.y)); }

std::string nearest_json(const Nearest& n) {
  std::string s = fmt::format(R"({{"where": "{}", "clearance": {}, "obstacle_point": {})", key(n.where),
                              format_double(n.clearance), point_json(n.obstacle_point));
  if (n.where == Nearest::Where::free)
    s += fmt::format(R"(, "retracted": {}, "retracted_clearance": {}, "edge": {}, "offset": {})",
                     point_json(n.retracted), format_double(n.retracted_clearance), n.edge, format_double(n.offset)) +
         (n.tile != kNoTile ? fmt::format(R"(, "tile": {})", n.tile) : "");
  return s + "}";
}

std::string route_line(const Route& r, double radius, const std::string& format, bool shortest) {
  ShortestPath sp;
  const bool with_sp = shortest && r.outcome == Route::Outcome::found && shortest_path(r, sp).ok();
  if (format == "geojson") {  // one FeatureCollection per line: route, shortest path, start, goal
    std::string features;
    const auto add = [&](const std::string& geometry, const std::string& properties) {
      features += fmt::format(R"({}{{"type": "Feature", "geometry": {}, "properties": {{{}}}}})",
                              features.empty() ? "" : ", ", geometry, properties);
    };
    const auto line = [&](const std::vector<Vec2>& pts) {
      std::string c;
      for (const Vec2& p : pts) c += (c.empty() ? "" : ", ") + point_json(p);
      return fmt::format(R"({{"type": "LineString", "coordinates": [{}]}})", c);
    };
    const std::string common = fmt::format(R"("outcome": "{}", "radius": {})", key(r.outcome), format_double(radius));
    if (r.outcome == Route::Outcome::found) {
      add(line(r.points), common + fmt::format(R"(, "kind": "route", "length": {}, "ecm_length": {})",
                                               format_double(r.length), format_double(r.ecm_length)));
      if (with_sp)
        add(line(sp.points), common + fmt::format(R"(, "kind": "shortest", "length": {})", format_double(sp.length)));
      add(fmt::format(R"({{"type": "Point", "coordinates": {}}})", point_json(r.points.front())),
          common + R"(, "kind": "start")");
      add(fmt::format(R"({{"type": "Point", "coordinates": {}}})", point_json(r.points.back())),
          common + R"(, "kind": "goal")");
    } else {
      add("null", common + fmt::format(R"(, "kind": "no route", "why": "{}")", to_string(r.outcome)));
    }
    return fmt::format(R"({{"type": "FeatureCollection", "features": [{}]}})", features);
  }
  if (format == "json") {
    std::string pts, sps, corridor;
    for (const Vec2& p : r.points) pts += (pts.empty() ? "" : ", ") + point_json(p);
    for (const Route::Portal& c : r.corridor)
      corridor += fmt::format("{}[{}, {}, {}]", corridor.empty() ? "" : ", ", format_double(c.at.x),
                              format_double(c.at.y), format_double(std::hypot(c.left.x - c.at.x, c.left.y - c.at.y)));
    for (const Vec2& p : sp.points) sps += (sps.empty() ? "" : ", ") + point_json(p);
    std::string pieces;
    for (const ShortestPath::Piece& p : sp.pieces) {
      pieces += fmt::format(R"({}{{"kind": "{}", "from": {}, "to": {}, "length": {})", pieces.empty() ? "" : ", ",
                            p.kind == ShortestPath::Piece::Kind::arc ? "arc" : "segment", point_json(p.from),
                            point_json(p.to), format_double(p.length));
      if (p.kind == ShortestPath::Piece::Kind::arc)
        pieces += fmt::format(R"(, "center": {}, "ccw": {})", point_json(p.center), p.ccw ? "true" : "false");
      pieces += "}";
    }
    const std::string extra = with_sp ? fmt::format(R"(, "shortest_length": {}, "shortest_points": [{}], )"
                                                    R"("shortest_pieces": [{}])",
                                                    format_double(sp.length), sps, pieces)
                                      : "";
    return fmt::format(R"({{"outcome": "{}", "radius": {}, "length": {}, "ecm_length": {}, "edges": {}, )"
                       R"("start": {}, "goal": {}, "points": [{}], "corridor": [{}]{}}})",
                       key(r.outcome), format_double(radius), format_double(r.length), format_double(r.ecm_length),
                       r.edges.size(), nearest_json(r.start), nearest_json(r.goal), pts, corridor, extra);
  }
  if (r.outcome != Route::Outcome::found) return fmt::format("{}: {}", key(r.outcome), to_string(r.outcome));
  if (with_sp) {
    std::uint64_t arcs = 0;
    for (const ShortestPath::Piece& p : sp.pieces) arcs += p.kind == ShortestPath::Piece::Kind::arc;
    return fmt::format("found: shortest length {} ({}, {}); the route along the ECM {}", format_double(sp.length),
                       counted(sp.pieces.size() - arcs, "segment"), counted(arcs, "arc"), format_double(r.length));
  }
  // Read tile by tile, a route has no global edge numbers to count.
  return fmt::format("found: length {} ({} along {}), {}", format_double(r.length), format_double(r.ecm_length),
                     r.edges.empty() ? "the ECM" : counted(r.edges.size(), "ECM edge"),
                     counted(r.points.size(), "point"));
}

Status bad_point(const std::string& what, const std::vector<double>& v) {
  return Status::usage(
      fmt::format("{} {} {}: expected two finite numbers", what, v.size() > 0 ? v[0] : 0.0, v.size() > 1 ? v[1] : 0.0));
}

Status run_path(const PathCommand& o) {
  if (o.queries.empty() && (o.from.size() != 2 || o.to.size() != 2))
    return Status::usage("give --from X Y and --to X Y, or --queries FILE");
  if (!o.queries.empty() && (!o.from.empty() || !o.to.empty()))
    return Status::usage("--queries replaces --from and --to: give one or the other");
  for (const auto& [name, v] : {std::pair{"--from", &o.from}, std::pair{"--to", &o.to}})
    if (!v->empty() && (!std::isfinite((*v)[0]) || !std::isfinite((*v)[1]))) return bad_point(name, *v);
  if (!std::isfinite(o.radius) || o.radius < 0)
    return Status::usage(fmt::format("--radius {}: expected a finite number >= 0", o.radius));
  if (!std::isfinite(o.tile_cache_mb) || o.tile_cache_mb < 0 || o.tile_cache_mb > 1 << 30)
    return Status::usage(fmt::format("--tile-cache {}: expected megabytes, 0 to 2^30", o.tile_cache_mb));
  EcmQuery q;
  const auto t0 = std::chrono::steady_clock::now();
  QueryOptions options;
  options.tile_cache_bytes = static_cast<std::uint64_t>(std::ceil(o.tile_cache_mb * 1024 * 1024));
  TECM_RETURN_IF_ERROR(q.open(o.input, options));
  if (q.tile_by_tile() && o.landmarks > 0)
    return Status::usage(fmt::format(
        "--landmarks {} with --tile-cache: landmarks need the whole ECM; give one or the other", o.landmarks));
  const int landmarks = q.tile_by_tile() ? 0 : o.landmarks >= 0 ? o.landmarks : (o.queries.empty() ? 0 : 8);
  q.prepare_landmarks(static_cast<unsigned>(landmarks), static_cast<unsigned>(o.threads));
  const double open_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.queries.empty()) {
    const Route r = q.route({o.from[0], o.from[1]}, {o.to[0], o.to[1]}, o.radius);
    if (r.outcome == Route::Outcome::unreadable) return Status::bad_input(r.error);
    fmt::print("{}\n", route_line(r, o.radius, o.format, o.shortest));
    return {};
  }
  // One query per line: "X0 Y0 X1 Y1 [RADIUS]"; '#' starts a comment.
  std::FILE* in = o.queries == "-" ? stdin : std::fopen(o.queries.c_str(), "r");
  if (!in) return Status::io_error("cannot open the queries", SourceLocation{o.queries});
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(in == stdin ? nullptr : in, &std::fclose);
  char buf[4096];
  std::uint64_t line = 0, count = 0;
  struct Query {
    Vec2 from, to;
    double radius;
  };
  std::vector<Query> list;
  while (std::fgets(buf, sizeof buf, in)) {
    ++line;
    std::string text(buf);
    if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    std::istringstream fields(text);
    std::vector<double> v;
    std::string word;
    while (fields >> word) {
      double x = 0;
      const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), x);
      if (ec != std::errc() || end != word.data() + word.size() || !std::isfinite(x))
        return Status::bad_input(fmt::format("found '{}' where a finite number was expected", word),
                                 SourceLocation{o.queries, line});
      v.push_back(x);
    }
    if (v.empty()) continue;
    if (v.size() != 4 && v.size() != 5)
      return Status::bad_input(fmt::format("{} numbers; expected X0 Y0 X1 Y1 [RADIUS]", v.size()),
                               SourceLocation{o.queries, line});
    const double radius = v.size() == 5 ? v[4] : o.radius;
    if (radius < 0)
      return Status::bad_input(fmt::format("radius {}: expected >= 0", radius), SourceLocation{o.queries, line});
    list.push_back({{v[0], v[1]}, {v[2], v[3]}, radius});
  }
  // The queries run in parallel on one open file; the results keep their order.
  std::vector<std::string> out(list.size());
  std::vector<std::string> unreadable(list.size());
  const auto t1 = std::chrono::steady_clock::now();
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, list.size(), [&](std::size_t i) {
      const Query& qq = list[i];
      const Route r = q.route(qq.from, qq.to, qq.radius);
      if (r.outcome == Route::Outcome::unreadable) unreadable[i] = r.error;
      out[i] = route_line(r, qq.radius, o.format, o.shortest);
    });
  });
  count = list.size();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  // A damaged tile is an error, not an answer: nothing is printed.
  for (std::size_t i = 0; i < list.size(); ++i)
    if (!unreadable[i].empty()) return Status::bad_input(fmt::format("query {}: {}", i + 1, unreadable[i]));
  for (const std::string& l : out) fmt::print("{}\n", l);
  if (!o.quiet)
    fmt::print(stderr, "tiled_ecm: path: {} in {:.3f} s on {} ({:.0f} queries/s; the file opened in {:.3f} s{})\n",
               counted(count, "query", "queries"), s,
               counted(static_cast<std::uint64_t>(arena.max_concurrency()), "thread"),
               s > 0 ? static_cast<double>(count) / s : 0.0, open_s,
               q.landmarks() > 0 ? fmt::format(", with {}", counted(q.landmarks(), "landmark")) : "");
  if (!o.quiet && q.tile_by_tile()) {
    const TileCacheStats c = q.tile_cache();
    fmt::print(stderr,
               "tiled_ecm: path: tile by tile: {} of {} read ({} reads, {} cache hits), at most {:.1f} MiB "
               "of tiles held (limit {:.1f} MiB)\n",
               counted(c.tiles_read, "tile"), c.tiles, c.loads, c.hits, static_cast<double>(c.most_bytes) / 1048576.0,
               static_cast<double>(c.limit) / 1048576.0);
  }
  return {};
}

}  // namespace

void add_path_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<PathCommand>();
  CLI::App* cmd = app.add_subcommand(
      "path",
      "Route a disk of a given radius along the ECM: from the start straight to its retraction onto the medial axis, "
      "along edges whose least clearance admits the disk (A*, by length), to the goal's retraction and the goal; with "
      "--shortest, the shortest path for the disk inside that corridor (segments, and arcs of the disk's radius "
      "around corners)");
  cmd->add_option("file", o->input, "The ECM, a .ecm.h5 file written by 'tiled_ecm build' (either format)")
      ->required()
      ->type_name("FILE.ecm.h5");
  cmd->add_option("--from", o->from, "The start, world units")->expected(2)->type_name("X Y");
  cmd->add_option("--to", o->to, "The goal, world units")->expected(2)->type_name("X Y");
  cmd->add_option("--radius", o->radius, "The disk's radius, world units (>= 0)")->capture_default_str();
  cmd->add_option("--format", o->format,
                  "text (one line per route), json (one object per line) or geojson (one FeatureCollection per "
                  "line: the route and the shortest path as LineStrings, the start and the goal as Points)")
      ->check(CLI::IsMember({"text", "json", "geojson"}))
      ->capture_default_str();
  cmd->add_option("--queries", o->queries,
                  "Many queries, one per line: X0 Y0 X1 Y1 [RADIUS] ('-': standard input); one result per line, "
                  "in order, and queries per second on stderr")
      ->type_name("FILE");
  cmd->add_flag("--shortest", o->shortest,
                "Also the shortest path for the disk inside the route's corridor: straight segments tangent to "
                "circles of the radius around the obstacle corners it bends at, and arcs along them (json: "
                "shortest_pieces; the polyline shortest_points samples arcs every 5 degrees)");
  cmd->add_option("--threads", o->threads, "With --queries: worker threads sharing the open file; 0 = all cores")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  cmd->add_option("--landmarks", o->landmarks,
                  "Landmarks that steer the search (ALT): each one's distance along the ECM to every vertex, "
                  "prepared when the file is opened (one Dijkstra each, 4 bytes a vertex); the routes are the "
                  "same, found sooner.  Default: 8 with --queries, none for one query; 0 = none")
      ->check(CLI::Range(0, static_cast<int>(EcmQuery::kMaxLandmarks)))
      ->type_name("N");
  cmd->add_option("--tile-cache", o->tile_cache_mb,
                  "A tile-major file (built with --format 2): read its tiles as the searches reach them instead "
                  "of joining the whole ECM when it is opened, keeping at most this many MiB of them (least "
                  "recently used first out).  The same routes, in memory bounded by the cache and the "
                  "obstacles; no landmarks.  0 = join the file whole")
      ->type_name("MB");
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but the results and errors");
  cmd->callback([o, &run] { run = [o] { return run_path(*o); }; });
}

}  // namespace tecm::cli
