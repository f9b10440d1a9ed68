# The floor plan drawn from a room's measurements: SVG, and DXF through Debian's dxflib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DXFLIB REQUIRED IMPORTED_TARGET dxflib)
metricsfm_add_stage(floorplan
  SOURCES floor_plan.cpp svg.cpp dxf.cpp
  DEPS metricsfm_measure metricsfm_geometry metricsfm_common Eigen3::Eigen PkgConfig::DXFLIB)
