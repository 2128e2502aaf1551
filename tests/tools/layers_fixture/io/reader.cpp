// An io file that includes the tiler: refused as well.
#include "io/reader.h"
#include "tiler/tile_grid.h"
