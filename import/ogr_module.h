// The one entry point of libtiled_ecm_ogr.so, the GDAL/OGR reader.  GDAL
// and its hundred libraries cost every start of a program that links them
// about 80 ms, so the binary does not: import/ogr_import.cpp loads this module
// the first time a GIS file is read (dlopen), and only then.
#pragma once

#include <string>
#include <vector>

#include "tiled_ecm/import/scene_input.h"

namespace tecm {

/// One primitive as the GIS file holds it, in world units (--scale applied).
struct OgrItem {
  Kind kind = Kind::point;  ///< polygon, hole (of the polygon before it), polyline or point
  std::vector<double> values;
  std::string where;  ///< "layer 'L' feature F", for messages
};

/// Reads every feature of the layers asked for (options.layers, .where,
/// .scale) into `items`, counting into `report`.
using OgrReadFunction = Status (*)(const std::string& path, const ImportOptions& options, ImportReport& report,
                                   std::vector<OgrItem>& items);

}  // namespace tecm

/// The module's exported symbol: a tecm::OgrReadFunction.
extern "C" tecm::Status tecm_read_ogr(const std::string& path, const tecm::ImportOptions& options,
                                      tecm::ImportReport& report, std::vector<tecm::OgrItem>& items);
