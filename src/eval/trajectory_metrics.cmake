# rpk::eval fragment: ATE / RPE (TUM RGB-D benchmark definitions).
list(APPEND RPK_EVAL_SOURCES ${CMAKE_CURRENT_LIST_DIR}/trajectory_metrics.cpp)
