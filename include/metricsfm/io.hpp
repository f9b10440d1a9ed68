// The io stage: every file format metricsfm shares with COLMAP and with point-cloud tools.
#pragma once

#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/camera_models.hpp"
#include "metricsfm/io/database.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
