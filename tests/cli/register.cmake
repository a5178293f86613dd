# End-to-end tests of `rpk register` (uses the registration scene helpers).
list(APPEND RPK_CLI_TEST_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/test_cli_register.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../registration/registration_scenes.cpp
)
