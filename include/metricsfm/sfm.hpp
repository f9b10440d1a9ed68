// The sfm stage: driving COLMAP's mapper (and the rest of the colmap program).
#pragma once

#include "metricsfm/sfm/colmap_runner.hpp"
