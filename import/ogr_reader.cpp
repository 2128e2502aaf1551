// libtiled_ecm_ogr.so: GIS vector data through GDAL/OGR (docs/IMPORT.md "GIS
// vector data"), every layer unless --layer names some, filtered by --where,
// coordinates times --scale, as plain primitives (import/ogr_module.h):
// polygons with their holes, polylines, points.  import/ogr_import.cpp makes
// the scene of them.
#include <fmt/format.h>
#include <gdal/cpl_error.h>
#include <gdal/gdal_priv.h>
#include <gdal/ogr_geometry.h>
#include <gdal/ogrsf_frmts.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include "tiled_ecm/import/ogr_module.h"
#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

/// GDAL's messages are collected here for one read, not printed.
struct QuietErrors {
  QuietErrors() { CPLPushErrorHandler(CPLQuietErrorHandler); }
  ~QuietErrors() { CPLPopErrorHandler(); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;
};

std::string gdal_message() {
  const char* m = CPLGetLastErrorMsg();
  return m && *m ? fmt::format(" (GDAL: {})", m) : std::string();
}

class OgrReader {
 public:
  OgrReader(const std::string& path, const ImportOptions& o, ImportReport& report, std::vector<OgrItem>& items)
      : path_(path), o_(o), report_(report), items_(items) {}

  Status feature_geometry(const OGRGeometry* g, const std::string& where) {
    if (!g || g->IsEmpty()) {
      ++report_.empty;
      return {};
    }
    const OGRwkbGeometryType type = wkbFlatten(g->getGeometryType());
    switch (type) {
      case wkbPoint: {
        const auto* p = g->toPoint();
        std::vector<double> v;
        TECM_RETURN_IF_ERROR(put(p->getX(), p->getY(), v, where));
        items_.push_back({Kind::point, std::move(v), where});
        ++report_.points;
        return {};
      }
      case wkbLineString:
      case wkbLinearRing: {
        std::vector<double> v;
        TECM_RETURN_IF_ERROR(curve(g->toSimpleCurve(), v, where, false));
        if (v.size() < 4) {  // one distinct point: a point obstacle
          ++report_.skipped;
          return {};
        }
        items_.push_back({Kind::polyline, std::move(v), where});
        ++report_.lines;
        return {};
      }
      case wkbPolygon:
      case wkbTriangle: {
        const OGRPolygon* poly = g->toPolygon();
        std::vector<double> v;
        TECM_RETURN_IF_ERROR(curve(poly->getExteriorRing(), v, where, true));
        if (v.size() < 6) {
          ++report_.skipped;
          warn(where + ": a polygon with fewer than 3 distinct corners is skipped");
          return {};
        }
        items_.push_back({Kind::polygon, std::move(v), where});
        for (int i = 0; i < poly->getNumInteriorRings(); ++i) {
          std::vector<double> h;
          TECM_RETURN_IF_ERROR(curve(poly->getInteriorRing(i), h, where, true));
          if (h.size() < 6) continue;  // a hole of no area
          items_.push_back({Kind::hole, std::move(h), where});
        }
        ++report_.polygons;
        return {};
      }
      case wkbMultiPoint:
      case wkbMultiLineString:
      case wkbMultiPolygon:
      case wkbGeometryCollection:
      case wkbPolyhedralSurface:
      case wkbTIN: {
        if (type == wkbPolyhedralSurface || type == wkbTIN) {
          const auto* s = dynamic_cast<const OGRPolyhedralSurface*>(g);
          for (int i = 0; s && i < s->getNumGeometries(); ++i)
            TECM_RETURN_IF_ERROR(feature_geometry(s->getGeometryRef(i), where));
          return {};
        }
        const OGRGeometryCollection* c = g->toGeometryCollection();
        for (int i = 0; i < c->getNumGeometries(); ++i)
          TECM_RETURN_IF_ERROR(feature_geometry(c->getGeometryRef(i), where));
        return {};
      }
      default:
        if (g->hasCurveGeometry()) {  // arcs: as polylines of short chords
          OGRGeometryUniquePtr linear(g->getLinearGeometry());
          if (linear && !linear->hasCurveGeometry()) return feature_geometry(linear.get(), where);
        }
        ++report_.skipped;
        warn(fmt::format("{}: a {} is not a point, line or polygon and is skipped", where,
                         OGRGeometryTypeToName(g->getGeometryType())));
        return {};
    }
  }

 private:
  void warn(std::string w) {
    if (report_.warnings.size() < 20) report_.warnings.push_back(path_ + ": " + std::move(w));
  }

  Status put(double x, double y, std::vector<double>& v, const std::string& where) const {
    const double sx = x * o_.scale, sy = y * o_.scale;
    if (!std::isfinite(sx) || !std::isfinite(sy) || std::abs(sx) > kMaxWorldCoordinate ||
        std::abs(sy) > kMaxWorldCoordinate)
      return Status::bad_input(fmt::format("{}: coordinate ({}, {}) times --scale {} is not a finite number of "
                                           "magnitude at most 2^52",
                                           where, format_double(x), format_double(y), format_double(o_.scale)),
                               SourceLocation{path_});
    v.push_back(sx);
    v.push_back(sy);
    return {};
  }

  /// The points of a curve, repeats dropped; a ring without its closing point.
  Status curve(const OGRCurve* c, std::vector<double>& v, const std::string& where, bool ring) const {
    if (!c) return {};
    OGRGeometryUniquePtr linear;
    const OGRSimpleCurve* s = nullptr;
    if (wkbFlatten(c->getGeometryType()) == wkbLineString || wkbFlatten(c->getGeometryType()) == wkbLinearRing) {
      s = c->toSimpleCurve();
    } else {
      linear.reset(c->getLinearGeometry());
      if (!linear) return {};
      s = dynamic_cast<const OGRSimpleCurve*>(linear.get());
      if (!s) return {};
    }
    for (int i = 0; i < s->getNumPoints(); ++i) {
      TECM_RETURN_IF_ERROR(put(s->getX(i), s->getY(i), v, where));
      const std::size_t n = v.size();
      if (n >= 4 && v[n - 1] == v[n - 3] && v[n - 2] == v[n - 4]) v.resize(n - 2);
    }
    const std::size_t n = v.size();
    if (ring && n >= 4 && v[0] == v[n - 2] && v[1] == v[n - 1]) v.resize(n - 2);
    return {};
  }

  const std::string& path_;
  const ImportOptions& o_;
  ImportReport& report_;
  std::vector<OgrItem>& items_;
};

}  // namespace

}  // namespace tecm

extern "C" tecm::Status tecm_read_ogr(const std::string& path, const tecm::ImportOptions& o, tecm::ImportReport& report,
                                      std::vector<tecm::OgrItem>& items) {
  using namespace tecm;
  if (!(o.scale > 0) || !std::isfinite(o.scale))
    return Status::usage(fmt::format("--scale {}: expected a positive number", format_double(o.scale)));
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  const QuietErrors quiet;
  CPLErrorReset();
  GDALDatasetUniquePtr ds(
      GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!ds)
    return Status::bad_input(fmt::format("cannot read as GIS vector data{}", gdal_message()), SourceLocation{path});
  std::vector<OGRLayer*> layers;
  if (o.layers.empty()) {
    for (int i = 0; i < ds->GetLayerCount(); ++i) layers.push_back(ds->GetLayer(i));
  } else {
    for (const std::string& name : o.layers) {
      OGRLayer* l = ds->GetLayerByName(name.c_str());
      if (!l) {
        std::string names;
        for (int i = 0; i < ds->GetLayerCount(); ++i)
          names += fmt::format("{}'{}'", i ? ", " : "", ds->GetLayer(i)->GetName());
        return Status::bad_input(
            fmt::format("--layer {}: no such layer (it has {})", name, names.empty() ? std::string("none") : names),
            SourceLocation{path});
      }
      layers.push_back(l);
    }
  }
  if (layers.empty()) return Status::bad_input("no layers (expected GIS vector data)", SourceLocation{path});
  OgrReader reader(path, o, report, items);
  for (OGRLayer* layer : layers) {
    if (!o.where.empty() && layer->SetAttributeFilter(o.where.c_str()) != OGRERR_NONE)
      return Status::usage(fmt::format("--where \"{}\" on layer '{}' of {}: not a valid OGR attribute filter{}",
                                       o.where, layer->GetName(), path, gdal_message()));
    layer->ResetReading();
    CPLErrorReset();
    while (true) {
      OGRFeatureUniquePtr f(layer->GetNextFeature());
      if (!f) break;
      ++report.features;
      const std::string where = fmt::format("layer '{}' feature {}", layer->GetName(), f->GetFID());
      for (int i = 0; i < f->GetGeomFieldCount(); ++i)
        TECM_RETURN_IF_ERROR(reader.feature_geometry(f->GetGeomFieldRef(i), where));
    }
    if (CPLGetLastErrorType() >= CE_Failure)
      return Status::bad_input(fmt::format("layer '{}': cannot read every feature{}", layer->GetName(), gdal_message()),
                               SourceLocation{path});
  }
  return {};
}
