list(APPEND RPK_IO_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_carmen.cpp ${CMAKE_CURRENT_LIST_DIR}/test_relations.cpp)
