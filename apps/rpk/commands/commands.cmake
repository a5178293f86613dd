# Command sources of the rpk CLI, one per verb. Add a line per new verb.
target_sources(rpk PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/version.cpp
  ${CMAKE_CURRENT_LIST_DIR}/render.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view.cpp
  ${CMAKE_CURRENT_LIST_DIR}/info.cpp
  ${CMAKE_CURRENT_LIST_DIR}/convert.cpp
  ${CMAKE_CURRENT_LIST_DIR}/eval.cpp
  ${CMAKE_CURRENT_LIST_DIR}/downsample.cpp
  ${CMAKE_CURRENT_LIST_DIR}/normals.cpp
  ${CMAKE_CURRENT_LIST_DIR}/register.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sim.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scan2d.cpp
  ${CMAKE_CURRENT_LIST_DIR}/eval_relations.cpp
  ${CMAKE_CURRENT_LIST_DIR}/recognize.cpp
)
