// The Python module `tiled_ecm` (pybind11): queries on a built .ecm.h5 file
// (query/ecm_query.h) with numpy arrays.
//
//   import tiled_ecm
//   ecm = tiled_ecm.open("level.ecm.h5")
//   ecm.nearest((10, 30))            # dict: where, clearance, obstacle_point, retracted, ...
//   r = ecm.route((10, 30), (90, 30), radius=0.5)
//   r.outcome, r.length, r.points    # points: an (N, 2) float64 array
//   p = tiled_ecm.shortest_path(r)   # (points, length) for the route's disk
//   tiled_ecm.shortest_path_pieces(r)  # [dict: kind 'segment' or 'arc', from, to, length, center, ccw]
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "tiled_ecm/query/ecm_query.h"

namespace py = pybind11;

namespace {

using tecm::EcmQuery;
using tecm::Nearest;
using tecm::Route;
using tecm::Vec2;

py::array_t<double> to_array(const std::vector<Vec2>& points) {
  py::array_t<double> a({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    m(static_cast<py::ssize_t>(i), 0) = points[i].x;
    m(static_cast<py::ssize_t>(i), 1) = points[i].y;
  }
  return a;
}

Vec2 to_point(const py::sequence& s, const char* what) {
  if (py::len(s) != 2) throw py::value_error(std::string(what) + ": expected (x, y)");
  return {s[0].cast<double>(), s[1].cast<double>()};
}

py::array_t<double> to_array(Vec2 p) {
  py::array_t<double> a(py::ssize_t{2});
  auto m = a.mutable_unchecked<1>();
  m(0) = p.x;
  m(1) = p.y;
  return a;
}

py::dict nearest_dict(const Nearest& n) {
  py::dict d;
  d["where"] = tecm::key(n.where);
  d["clearance"] = n.clearance;
  d["obstacle_point"] = to_array(n.obstacle_point);
  if (n.where == Nearest::Where::free) {
    d["retracted"] = to_array(n.retracted);
    d["retracted_clearance"] = n.retracted_clearance;
    d["edge"] = n.edge;
    d["offset"] = n.offset;
    if (n.tile != tecm::kNoTile) d["tile"] = n.tile;
  }
  if (!n.error.empty()) d["error"] = n.error;
  return d;
}

/// The route's shortest path; a route that was not found is a ValueError.
tecm::ShortestPath shortest_of(const Route& r) {
  tecm::ShortestPath sp;
  if (const tecm::Status s = tecm::shortest_path(r, sp); !s.ok()) throw py::value_error(s.to_string());
  return sp;
}

}  // namespace

PYBIND11_MODULE(tiled_ecm, m) {
  m.doc() = "Queries on an ECM built by tiled_ecm: nearest obstacle point, retraction, routes for a disk";
  py::class_<Route>(m, "Route", "A route for a disk along the ECM (tiled_ecm path)")
      .def_property_readonly("outcome", [](const Route& r) { return tecm::key(r.outcome); })
      .def_property_readonly("found", [](const Route& r) { return r.outcome == Route::Outcome::found; })
      .def_property_readonly("length", [](const Route& r) { return r.length; })
      .def_property_readonly("ecm_length", [](const Route& r) { return r.ecm_length; })
      .def_property_readonly("points", [](const Route& r) { return to_array(r.points); })
      .def_property_readonly("edges", [](const Route& r) { return r.edges; })
      .def_property_readonly("searched", [](const Route& r) { return r.searched; })
      .def_property_readonly("error", [](const Route& r) { return r.error; })
      .def_property_readonly("start", [](const Route& r) { return nearest_dict(r.start); })
      .def_property_readonly("goal", [](const Route& r) { return nearest_dict(r.goal); })
      .def("__repr__", [](const Route& r) {
        return "<tiled_ecm.Route " + std::string(tecm::key(r.outcome)) + " length " + std::to_string(r.length) + ">";
      });
  py::class_<EcmQuery, std::shared_ptr<EcmQuery>>(m, "Ecm", "An open .ecm.h5 file; threads may query it at once")
      .def_property_readonly("tile_by_tile", &EcmQuery::tile_by_tile)
      .def(
          "tile_cache",
          [](const EcmQuery& q) {
            const tecm::TileCacheStats c = q.tile_cache();
            py::dict d;
            d["tiles"] = c.tiles;
            d["tiles_read"] = c.tiles_read;
            d["loads"] = c.loads;
            d["hits"] = c.hits;
            d["resident"] = c.resident;
            d["bytes"] = c.bytes;
            d["most_bytes"] = c.most_bytes;
            d["limit"] = c.limit;
            return d;
          },
          "Tile by tile: the tiles read, the cache's hits and bytes, as a dict")
      .def(
          "nearest", [](const EcmQuery& q, const py::sequence& p) { return nearest_dict(q.nearest(to_point(p, "p"))); },
          py::arg("point"), "The nearest obstacle point and the retraction onto the ECM, as a dict")
      .def(
          "route",
          [](const EcmQuery& q, const py::sequence& a, const py::sequence& b, double radius) {
            if (!(radius >= 0)) throw py::value_error("radius: expected a number >= 0");
            const Vec2 from = to_point(a, "start"), to = to_point(b, "goal");
            py::gil_scoped_release unlocked;  // other Python threads query meanwhile
            return q.route(from, to, radius);
          },
          py::arg("start"), py::arg("goal"), py::arg("radius") = 0.0,
          "A* along edges whose least clearance admits a disk of this radius");
  m.def(
      "open",
      [](const std::string& path, unsigned landmarks, double tile_cache_mb) {
        if (landmarks > EcmQuery::kMaxLandmarks)
          throw py::value_error("landmarks " + std::to_string(landmarks) + ": expected 0 to " +
                                std::to_string(EcmQuery::kMaxLandmarks));
        if (!(tile_cache_mb >= 0 && tile_cache_mb <= 1 << 30))
          throw py::value_error("tile_cache_mb " + std::to_string(tile_cache_mb) + ": expected 0 to 2^30");
        auto q = std::make_shared<EcmQuery>();
        py::gil_scoped_release unlocked;
        tecm::QueryOptions options;
        options.tile_cache_bytes = static_cast<std::uint64_t>(std::ceil(tile_cache_mb * 1024 * 1024));
        if (const tecm::Status s = q->open(path, options); !s.ok()) throw std::runtime_error(s.to_string());
        if (q->tile_by_tile() && landmarks > 0) {
          py::gil_scoped_acquire locked;
          throw py::value_error("landmarks need the whole ECM: not with tile_cache_mb");
        }
        q->prepare_landmarks(landmarks);
        return q;
      },
      py::arg("path"), py::arg("landmarks") = 0u, py::arg("tile_cache_mb") = 0.0,
      "Reads and checks an .ecm.h5 file (either format); with landmarks (8 is a good number for many queries), "
      "each one's distance along the ECM to every vertex is prepared so that route() searches less (the same "
      "routes).  With tile_cache_mb, a tile-major file is read tile by tile as routes reach its tiles, keeping "
      "at most that many MiB of them, instead of being joined whole (no landmarks then)");
  m.def(
      "shortest_path",
      [](const Route& r) {
        const tecm::ShortestPath sp = shortest_of(r);
        return py::make_tuple(to_array(sp.points), sp.length);
      },
      py::arg("route"),
      "The shortest path for the route's disk inside its corridor: (an (N, 2) array, its length); radius 0: "
      "start, the obstacle corners it bends at, goal; a disk: arcs sampled every 5 degrees");
  m.def(
      "shortest_path_pieces",
      [](const Route& r) {
        const tecm::ShortestPath sp = shortest_of(r);
        py::list out;
        for (const tecm::ShortestPath::Piece& p : sp.pieces) {
          py::dict d;
          const bool arc = p.kind == tecm::ShortestPath::Piece::Kind::arc;
          d["kind"] = arc ? "arc" : "segment";
          d["from"] = py::make_tuple(p.from.x, p.from.y);
          d["to"] = py::make_tuple(p.to.x, p.to.y);
          d["length"] = p.length;
          if (arc) {
            d["center"] = py::make_tuple(p.center.x, p.center.y);
            d["ccw"] = p.ccw;
          }
          out.append(d);
        }
        return out;
      },
      py::arg("route"),
      "The same path as its pieces: dicts with kind ('segment' or 'arc'), from, to, length, and for arcs "
      "center (the obstacle corner) and ccw (counter-clockwise: the obstacle on the left)");
}
