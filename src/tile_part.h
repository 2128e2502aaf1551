// What one tile contributes to the ECM (DESIGN.md §3, docs/FORMAT.md
// "format_version 2"): MA(F) clipped to the tile's core.  The tiler makes it,
// the merge joins the parts, and a tile-major .ecm.h5 file stores one part
// per tile, so the vocabulary lives here, below all three.
//
//  - owned: the nodes the core owns (half-open: x0 <= x < x1, y0 <= y < y1),
//    each with its degree in MA(F) (2: an event point; otherwise an ECM
//    vertex);
//  - fragments: the stretches of MA(F)'s pieces that lie in the core, between
//    breakpoints that are nodes or seam points.  A fragment names its ends: a
//    node the tile owns, a node another tile owns (refs: on the core's closed
//    boundary) or a seam point (the piece's crossing with a seam line, from
//    src/kernel/bisector.h), which two tiles compute bitwise equal.
#pragma once

#include <cstdint>
#include <vector>

#include "tiled_ecm/src/medial_axis.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

/// A seam point's identity: the crossing number `ordinal` (by the curve's
/// parameter) of the bisector of sites a < b (`sides` for two segments) with
/// the line {axis coordinate == coord}.
struct SeamKey {
  SiteId a = 0, b = 0;
  std::uint8_t sides = 0, axis = 0, ordinal = 0;
  std::int64_t coord = 0;
  friend auto operator<=>(const SeamKey&, const SeamKey&) = default;
  friend bool operator==(const SeamKey&, const SeamKey&) = default;
};

struct SeamPoint {
  SeamKey key;
  LPoint q;  ///< grid units; the data both tiles must agree on
};

/// A fragment's end: a node the tile owns (index into TilePart::owned), a
/// node another tile owns (index into TilePart::refs) or a seam point (index
/// into TilePart::seams, one entry per fragment end).
struct FragmentEnd {
  enum Kind : std::uint8_t { owned, ref, seam };
  Kind kind = owned;
  std::uint32_t index = 0;
  friend auto operator<=>(const FragmentEnd&, const FragmentEnd&) = default;
};

struct Fragment {
  FragmentEnd end[2];
  SiteId a = 0, b = 0;
};

struct TilePart {
  MaGraph owned;                      ///< nodes owned by the core (no pieces)
  std::vector<std::uint32_t> degree;  ///< per owned node: its pieces in MA(F)
  MaGraph refs;                       ///< nodes of other tiles that fragments end at (no pieces)
  std::vector<SeamPoint> seams;
  std::vector<Fragment> fragments;
};

/// A fragment end that is not a node the tile owns: where the chain of
/// fragments leaves the tile's part.  A tile's portals are its fragments'
/// ends of kind seam or ref, in fragment order (end 0 before end 1).  The
/// link, filled by the merge, is the matching portal (tile, portal index) of
/// a seam point, or the node (tile, owned node index) of a ref.
struct Portal {
  enum Kind : std::uint8_t { seam = 1, node = 2 };
  LPoint q;
  std::uint32_t fragment = 0;
  std::uint8_t side = 0;
  Kind kind = seam;
  std::uint32_t link_tile = 0, link_index = 0;
};

/// The portals of a part, in order, links not yet set.
std::vector<Portal> portals_of(const TilePart& part);

/// Orders a part canonically, so that the same part of MA(F) gives the same
/// arrays whichever window computed it: owned nodes and refs by (key,
/// position), fragments turned to start at their smaller end and sorted by
/// (ends, sites), exact duplicates dropped, seams renumbered in fragment
/// order.
void canonicalize(TilePart& part);

class ByteWriter;
class ByteReader;

/// A graph's nodes and keys (not its pieces) as bytes (src/bytes.h), for the
/// records a distributed build's ranks exchange and spool.
void put_nodes(ByteWriter& w, const MaGraph& g);
/// Appends nodes put_nodes wrote to `g` (their keys after g's); false, and
/// `g` unchanged, when the bytes are short or a key range is out of bounds.
bool append_nodes(ByteReader& r, MaGraph& g);

/// Orders MA nodes by (key, position): the canonical node order of form_ecm.
bool node_less(const MaGraph& gx, const MaNode& x, const MaGraph& gy, const MaNode& y);

/// No node at a fragment end (a seam point), or no partner across it.
inline constexpr std::uint64_t kNoEnd = ~std::uint64_t{0};

namespace detail {
// join_fragments' errors, out of line (the header stays free of fmt).
Status sites_change_at_seam(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d);
Status chain_runs_into_itself(std::uint64_t fragment);
Status closed_seam_loop(std::uint64_t fragment);
}  // namespace detail

/// Joins fragments into the pieces of MA(F): a fragment between two different
/// nodes is one piece; a chain of fragments through seam points, from a node
/// to a node, is one piece.  Fragment f has ends 2f and 2f + 1; node_of(end)
/// is the node there (kNoEnd at a seam point), partner(end) the fragment end
/// across that seam point (kNoEnd: unmatched), sites_of(f) its (a, b).  With
/// `direct` false the caller has added the direct pieces already.  Every
/// fragment is used once; what is wrong is returned as an internal error
/// without a prefix (the merge's is a bug, a file's is bad input).
template <typename NodeOf, typename Partner, typename SitesOf>
Status join_fragments(std::uint64_t count, NodeOf&& node_of, Partner&& partner, SitesOf&& sites_of, bool direct,
                      std::vector<MaPiece>& pieces) {
  std::vector<char> used(count, 0);
  for (std::uint64_t f = 0; f < count; ++f) {
    if (used[f]) continue;
    const std::uint64_t e0 = node_of(2 * f), e1 = node_of(2 * f + 1);
    if (e0 != kNoEnd && e1 != kNoEnd) {  // direct (or a loop at one node)
      used[f] = 1;
      if (direct && e0 != e1) {
        const auto [a, b] = sites_of(f);
        pieces.push_back({static_cast<std::uint32_t>(e0), static_cast<std::uint32_t>(e1), a, b});
      }
      continue;
    }
    if (e0 == kNoEnd && e1 == kNoEnd) continue;  // inside a chain: reached from its end
    const int side = e0 != kNoEnd ? 0 : 1;
    const std::uint64_t n0 = side == 0 ? e0 : e1;
    const auto sites = sites_of(f);
    std::uint64_t cur = f;
    int enter = side;
    for (;;) {
      used[cur] = 1;
      if (sites_of(cur) != sites)
        return detail::sites_change_at_seam(sites.first, sites.second, sites_of(cur).first, sites_of(cur).second);
      const std::uint64_t exit = 2 * cur + static_cast<std::uint64_t>(1 - enter);
      if (const std::uint64_t n1 = node_of(exit); n1 != kNoEnd) {
        if (n0 != n1)
          pieces.push_back({static_cast<std::uint32_t>(n0), static_cast<std::uint32_t>(n1), sites.first, sites.second});
        break;
      }
      const std::uint64_t next = partner(exit);
      if (next == kNoEnd) return Status::internal("an unmatched seam end");
      cur = next / 2;
      enter = static_cast<int>(next % 2);
      if (cur >= count || used[cur]) return detail::chain_runs_into_itself(cur);
    }
  }
  for (std::uint64_t f = 0; f < count; ++f)
    if (!used[f]) return detail::closed_seam_loop(f);
  return {};
}

}  // namespace tecm
