# Freiburg relation error (Kuemmerle et al. 2009).
list(APPEND RPK_EVAL_SOURCES ${CMAKE_CURRENT_LIST_DIR}/relation_error.cpp)
