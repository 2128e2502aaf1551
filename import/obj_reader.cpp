// OBJ level meshes (docs/IMPORT.md "OBJ"): the walkable floor is the union of
// the faces whose winding normal is within --max-slope of --up (and that reach
// into --floor's band, when given), projected along up; steep faces in the
// band take their projection out of it (a wall seen from above is a line: a
// thin wall).  The box of the floor is the boundary; the rest of it is
// obstacle (import/free_region.h).
#include <fmt/format.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <vector>

#include "tiled_ecm/import/free_region.h"
#include "tiled_ecm/import/importers.h"
#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

using Vec3 = std::array<double, 3>;

struct Face {
  std::uint32_t first = 0, count = 0;  ///< corners in ObjMesh::corners
  std::uint64_t line = 0;
};

struct Corner {
  std::uint32_t vertex = 0;
  std::int64_t normal = -1;  ///< -1: none given
};

struct ObjMesh {
  std::vector<Vec3> vertices, normals;
  std::vector<Corner> corners;
  std::vector<Face> faces;
};

/// Splits off the next whitespace-separated token of `rest`.
std::string_view next_token(std::string_view& rest) {
  std::size_t i = 0;
  while (i < rest.size() && (rest[i] == ' ' || rest[i] == '\t' || rest[i] == '\r')) ++i;
  std::size_t j = i;
  while (j < rest.size() && rest[j] != ' ' && rest[j] != '\t' && rest[j] != '\r') ++j;
  const std::string_view token = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return token;
}

class ObjParser {
 public:
  ObjParser(const std::string& path, ImportReport& report) : path_(path), report_(report) {}

  Status parse(std::string_view text, ObjMesh& mesh) {
    std::string joined;  // a line continued with '\'
    std::uint64_t line_no = 0, first_line = 0;
    std::size_t pos = 0;
    while (pos < text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (!line.empty() && line.back() == '\\') {
        if (joined.empty()) first_line = line_no;
        joined.append(line.substr(0, line.size() - 1)).push_back(' ');
        continue;
      }
      if (!joined.empty()) {
        joined.append(line);
        TECM_RETURN_IF_ERROR(statement(joined, first_line, mesh));
        joined.clear();
      } else {
        TECM_RETURN_IF_ERROR(statement(line, line_no, mesh));
      }
    }
    if (!joined.empty()) TECM_RETURN_IF_ERROR(statement(joined, first_line, mesh));
    return {};
  }

 private:
  Status error(std::uint64_t line, std::string what) const {
    return Status::bad_input(std::move(what), SourceLocation{path_, line});
  }

  Status numbers(std::string_view rest, std::uint64_t line, std::string_view keyword, std::size_t min, std::size_t max,
                 double* out, std::size_t& count) const {
    count = 0;
    for (std::string_view t = next_token(rest); !t.empty(); t = next_token(rest)) {
      if (t.front() == '#') break;
      double v = 0;
      const char* b = t.data() + (t.front() == '+' ? 1 : 0);
      const auto [p, ec] = std::from_chars(b, t.data() + t.size(), v);
      if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(v))
        return error(line,
                     fmt::format("{}: '{}' is not a finite number (expected {} to {} numbers)", keyword, t, min, max));
      if (count == max) return error(line, fmt::format("{}: more than {} numbers (found '{}')", keyword, max, t));
      out[count++] = v;
    }
    if (count < min) return error(line, fmt::format("{}: {} number(s), expected at least {}", keyword, count, min));
    return {};
  }

  /// One index of a face corner: 1-based, or negative from the end.
  Status index(std::string_view t, std::uint64_t line, std::size_t size, const char* what, std::int64_t& out) const {
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size() || v == 0)
      return error(line, fmt::format("f: {} index '{}' is not a nonzero whole number", what, t));
    const std::int64_t n = static_cast<std::int64_t>(size);
    const std::int64_t i = v > 0 ? v - 1 : n + v;
    if (i < 0 || i >= n)
      return error(
          line, fmt::format("f: {} index {} is out of range: {} {} defined so far", what, v, n, n == 1 ? "is" : "are"));
    out = i;
    return {};
  }

  Status face(std::string_view rest, std::uint64_t line, ObjMesh& mesh) {
    Face f;
    f.first = static_cast<std::uint32_t>(mesh.corners.size());
    f.line = line;
    for (std::string_view t = next_token(rest); !t.empty(); t = next_token(rest)) {
      if (t.front() == '#') break;
      // v, v/vt, v//vn or v/vt/vn
      const std::size_t s1 = t.find('/');
      Corner c;
      std::int64_t v = 0;
      TECM_RETURN_IF_ERROR(index(t.substr(0, s1), line, mesh.vertices.size(), "vertex", v));
      c.vertex = static_cast<std::uint32_t>(v);
      if (s1 != std::string_view::npos) {
        const std::size_t s2 = t.find('/', s1 + 1);
        if (s2 != std::string_view::npos && s2 + 1 < t.size())
          TECM_RETURN_IF_ERROR(index(t.substr(s2 + 1), line, mesh.normals.size(), "normal", c.normal));
      }
      mesh.corners.push_back(c);
    }
    f.count = static_cast<std::uint32_t>(mesh.corners.size() - f.first);
    if (f.count < 3) return error(line, fmt::format("f: {} corner(s), expected at least 3", f.count));
    mesh.faces.push_back(f);
    return {};
  }

  Status statement(std::string_view line, std::uint64_t line_no, ObjMesh& mesh) {
    std::string_view rest = line;
    const std::string_view keyword = next_token(rest);
    if (keyword.empty() || keyword.front() == '#') return {};
    double values[7];
    std::size_t n = 0;
    if (keyword == "v") {
      TECM_RETURN_IF_ERROR(numbers(rest, line_no, "v", 3, 7, values, n));  // x y z [w] or x y z r g b
      if (mesh.vertices.size() >= 0xffffffffu) return error(line_no, "more than 2^32 - 1 vertices");
      for (int d = 0; d < 3; ++d)
        if (std::abs(values[d]) > kMaxWorldCoordinate)
          return error(line_no, fmt::format("v: coordinate {} is beyond 2^52 (expected |x| <= {})",
                                            format_double(values[d]), format_double(kMaxWorldCoordinate)));
      mesh.vertices.push_back({values[0], values[1], values[2]});
    } else if (keyword == "vn") {
      TECM_RETURN_IF_ERROR(numbers(rest, line_no, "vn", 3, 3, values, n));
      mesh.normals.push_back({values[0], values[1], values[2]});
    } else if (keyword == "f" || keyword == "fo") {
      TECM_RETURN_IF_ERROR(face(rest, line_no, mesh));
    } else if (keyword == "vt" || keyword == "vp" || keyword == "o" || keyword == "g" || keyword == "s" ||
               keyword == "usemtl" || keyword == "mtllib" || keyword == "mg" || keyword == "lod" ||
               keyword == "usemap" || keyword == "maplib" || keyword == "shadow_obj" || keyword == "trace_obj") {
      // Names, groups, materials and texture coordinates: nothing for the floor.
    } else {
      // Lines, points, curves and surfaces, and statements we do not know.
      if (report_.ignored_lines++ == 0)
        report_.warnings.push_back(
            fmt::format("{}:{}: '{}' statements hold no face and are ignored", path_, line_no, keyword));
    }
    return {};
  }

  const std::string& path_;
  ImportReport& report_;
};

/// The plane coordinates of a 3D point seen from above, orientation kept
/// (a face wound counter-clockwise seen from +up stays counter-clockwise).
Vec2 project(const Vec3& p, int up) {
  switch (up) {
    case 0:
      return {p[1], p[2]};  // up x: (y, z)
    case 2:
      return {p[0], p[1]};  // up z: (x, y)
    default:
      return {p[0], -p[2]};  // up y: (x, -z)
  }
}

Status read_text(const std::string& path, std::string& out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status::io_error(fmt::format("cannot open: {}", std::strerror(errno)), SourceLocation{path});
  char buf[1 << 16];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, got);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return Status::io_error("cannot read the file", SourceLocation{path});
  return {};
}

}  // namespace

Status read_obj_file(const std::string& path, SceneSink& sink, const ImportOptions& o, ImportReport& report) {
  std::string text;
  TECM_RETURN_IF_ERROR(read_text(path, text));
  return read_obj_text(text, path, sink, o, report);
}

Status read_obj_text(std::string_view text, const std::string& path, SceneSink& sink, const ImportOptions& o,
                     ImportReport& report) {
  report.format = SceneFormat::obj;
  const int up = o.up == 'x' ? 0 : o.up == 'z' ? 2 : 1;
  if (!(o.max_slope >= 0 && o.max_slope < 90))
    return Status::usage(
        fmt::format("--max-slope {}: expected degrees from 0 up to (not including) 90", format_double(o.max_slope)));
  if (o.band && !(o.floor0 <= o.floor1))
    return Status::usage(
        fmt::format("--floor {} {}: expected Y0 <= Y1", format_double(o.floor0), format_double(o.floor1)));
  ObjMesh mesh;
  TECM_RETURN_IF_ERROR(ObjParser(path, report).parse(text, mesh));
  report.vertices = mesh.vertices.size();
  report.faces = mesh.faces.size();
  if (mesh.faces.empty())
    return Status::bad_input(
        fmt::format("no faces: {} vertices and no 'f' statement (expected an OBJ level mesh)", mesh.vertices.size()),
        SourceLocation{path});

  // Classify every face by its winding normal (Newell's method: exact enough
  // for an n-gon that is not quite planar) and its height along up.
  const double cos_max = std::cos(o.max_slope * M_PI / 180.0);
  enum Class : std::uint8_t { walkable, steep, skipped };
  std::vector<std::uint8_t> cls(mesh.faces.size(), skipped);
  Bbox floor_box;
  std::vector<Vec2> ring;
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    const Face& f = mesh.faces[i];
    report.triangles += f.count - 2;
    Vec3 n{0, 0, 0}, given{0, 0, 0};
    bool all_normals = true;
    double lo = INFINITY, hi = -INFINITY, perimeter = 0;
    for (std::uint32_t k = 0; k < f.count; ++k) {
      const Corner& c = mesh.corners[f.first + k];
      const Vec3& a = mesh.vertices[c.vertex];
      const Vec3& b = mesh.vertices[mesh.corners[f.first + (k + 1) % f.count].vertex];
      n[0] += (a[1] - b[1]) * (a[2] + b[2]);
      n[1] += (a[2] - b[2]) * (a[0] + b[0]);
      n[2] += (a[0] - b[0]) * (a[1] + b[1]);
      perimeter += std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
      lo = std::min(lo, a[up]);
      hi = std::max(hi, a[up]);
      if (c.normal < 0) {
        all_normals = false;
      } else {
        for (int d = 0; d < 3; ++d) given[d] += mesh.normals[static_cast<std::size_t>(c.normal)][d];
      }
    }
    const double len = std::hypot(n[0], n[1], n[2]);
    if (!(len > 1e-12 * perimeter * perimeter) || !std::isfinite(len)) {
      ++report.degenerate;
      continue;
    }
    const double facing = n[up] / len;
    if (all_normals && n[0] * given[0] + n[1] * given[1] + n[2] * given[2] < 0) ++report.inverted;
    if (o.band && (hi < o.floor0 || lo > o.floor1)) {
      ++report.outside_band;
      continue;
    }
    if (facing >= cos_max || (o.two_sided && -facing >= cos_max)) {
      cls[i] = walkable;
      ++report.walkable;
      for (std::uint32_t k = 0; k < f.count; ++k) {
        const Vec2 p = project(mesh.vertices[mesh.corners[f.first + k].vertex], up);
        floor_box.add(p.x, p.y);
      }
    } else {
      cls[i] = steep;
      ++report.steep;
    }
  }
  if (report.walkable == 0) {
    std::string why =
        fmt::format("no walkable face: none of the {} faces faces +{} within --max-slope {} degrees{}",
                    mesh.faces.size(), o.up, format_double(o.max_slope), o.band ? " in the --floor band" : "");
    if (report.inverted > 0)
      why += fmt::format("; {} wind against their vertex normals (vn): --two-sided takes faces either way up",
                         report.inverted);
    else if (!o.two_sided)
      why += "; --two-sided takes faces wound the other way, --up names another axis";
    return Status::bad_input(why, SourceLocation{path});
  }
  if (report.inverted > 0 && !o.two_sided)
    report.warnings.push_back(fmt::format(
        "{}: {} faces wind against their vertex normals (vn); the winding decides which way a face faces, as in "
        "Recast (--two-sided takes them either way)",
        path, report.inverted));
  GridSpec grid;
  TECM_RETURN_IF_ERROR(choose_grid(floor_box, o.grid, grid));
  FreeRegion region(grid, floor_box);
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    if (cls[i] == skipped) continue;
    const Face& f = mesh.faces[i];
    ring.clear();
    for (std::uint32_t k = 0; k < f.count; ++k)
      ring.push_back(project(mesh.vertices[mesh.corners[f.first + k].vertex], up));
    // A steep face blocks what it covers seen from above; one that covers
    // nothing (a vertical wall) is a wall along its projection.
    if (cls[i] == walkable)
      region.add_free_ring(ring);
    else
      region.add_blocking_ring(ring);
  }
  FreeRegionCounts counts;
  TECM_RETURN_IF_ERROR(region.emit(sink, path, counts));
  report.free_components = counts.outer_rings;
  report.islands = counts.inner_rings;
  report.walls = counts.walls;
  return {};
}

}  // namespace tecm
