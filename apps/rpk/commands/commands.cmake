# Command sources of the rpk CLI, one per verb. Add a line per new verb.
target_sources(rpk PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/version.cpp
)
