# rpk::eval (depends on core only). Fragments: trajectory metrics (ATE / RPE), relation errors.
set(RPK_EVAL_SOURCES)
include(${CMAKE_CURRENT_LIST_DIR}/trajectory_metrics.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/relation_metrics.cmake OPTIONAL)
if(RPK_EVAL_SOURCES)
  rpk_add_module(eval SOURCES ${RPK_EVAL_SOURCES} PUBLIC_DEPS rpk_core)
endif()
