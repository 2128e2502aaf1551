// The consumer's own src/status.h.  tiled_ecm's headers include theirs as
// "tiled_ecm/src/status.h"; were they to include "src/status.h", they would
// find this one first and fail to compile (no tecm::Status here).
#pragma once

inline int consumer_status() { return 0; }
