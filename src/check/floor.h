// The precision floor of Held's imprecision (issue: "precision at its floor"):
// for a node and its defining sites, the exact position (the point equidistant
// to them) computed to 256 bits with MPFR, rounded correctly to doubles.  The
// Held measure of that rounded point is the best any double output can do;
// the builder's stored nodes are measured against it.
#pragma once

#include <optional>
#include <vector>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/io/ecm_h5.h"

namespace tecm {

/// The correctly rounded exact node of `ids` near the stored (x, y), if the
/// sites determine one there (Newton from (x, y) converges) and all of them
/// meet it.  Where they converge to a point that some site of a key of four
/// or more misses (a collapse of vertices a sliver apart: there is no exact
/// node), none, and `unmet` is set.
std::optional<Vec2> exact_node_rounded(const EcmFile& f, const std::vector<SiteId>& ids, double x, double y,
                                       bool* unmet = nullptr);

}  // namespace tecm
