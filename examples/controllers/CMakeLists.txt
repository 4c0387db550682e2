# The example controller plug-ins: the paper's PD and a gain-scheduled PD (examples/controllers/
# README.md). Each is a C shared object that needs nothing of boomsim but its header.
foreach(law paper_pd scheduled_pd)
  add_library(${law} MODULE ${law}.c)
  target_include_directories(${law} PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(${law} PRIVATE m)
  set_target_properties(${law} PROPERTIES PREFIX "" C_STANDARD 11 C_VISIBILITY_PRESET default)
endforeach()
