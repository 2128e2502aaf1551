// A core header that includes the backend interface and has a line over 120
// columns: check_sources.py must refuse both (Sources.APlanted...Fail).
#pragma once
// clang-format off
#include "backends/backend.h"
#include "src/sites.h"
// A line over 120 columns, which the script must refuse as well: xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx
// clang-format on
