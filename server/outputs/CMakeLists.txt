# boomsim_outputs: the files of a run besides the pictures: CSV, metrics, checks, report, manifest.
add_library(boomsim_outputs
  trajectory_csv.cc
  trajectory_csv_derived.cc
  csv_metadata.cc
  metrics.cc
  hydraulic_metrics.cc
  manifest.cc
  frequencies.cc
  envelope.cc
  linear_model.cc
  stability_cases.cc
  report.cc
  report_cards.cc
  report_hydraulics.cc
  report_sway.cc
  check.cc
  warnings_report.cc
)
target_link_libraries(boomsim_outputs
  PUBLIC boomsim_job boomsim_base boomsim_sim boomsim_render_spec nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
# The manifest records the drawing libraries' versions from their headers (no linking).
target_include_directories(boomsim_outputs SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
