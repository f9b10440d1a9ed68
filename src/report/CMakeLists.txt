# Self-contained HTML reports.
metricsfm_add_stage(report SOURCES html.cpp eval_report.cpp run_report.cpp batch_report.cpp cloud_view.cpp
  DEPS metricsfm_batch metricsfm_io metricsfm_common nlohmann_json::nlohmann_json)

# The 3D view's script lives in cloud_view.js and is compiled in as a string literal; the copy is
# only rewritten when the script changed, so an unchanged script rebuilds nothing.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cloud_view.js)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cloud_view.js METRICSFM_VIEW_JS)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cloud_view_js.inc.new "R\"JS(${METRICSFM_VIEW_JS})JS\"\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/cloud_view_js.inc.new ${CMAKE_CURRENT_BINARY_DIR}/cloud_view_js.inc COPYONLY)
target_include_directories(metricsfm_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
