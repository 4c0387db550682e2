# boomsim_study: study files, their variants run in-process or as Slurm array tasks, the report.
add_library(boomsim_study
  study.cc
  study_sampling.cc
  study_variants.cc
  study_run.cc
  study_child.cc
  study_variant.cc
  slurm.cc
  study_check.cc
  study_regions.cc
  study_answers.cc
  study_labels.cc
  summary_columns.cc
  study_heatmaps.cc
  study_report.cc
  study_warnings.cc
)
target_link_libraries(boomsim_study
  PUBLIC boomsim_run boomsim_outputs boomsim_job boomsim_base boomsim_sim boomsim_render_spec)
