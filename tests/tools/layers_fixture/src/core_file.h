// A core header that includes the backend interface: check_layers.py must
// refuse it (the Layers.APlantedWrongIncludeFails test).
#pragma once

#include "backends/backend.h"
#include "src/sites.h"
