# rpk::registration. Fragments: 3D ICP family + global registration, 2D ICP.
set(RPK_REGISTRATION_SOURCES)
include(${CMAKE_CURRENT_LIST_DIR}/registration3d.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/registration2d.cmake OPTIONAL)
if(RPK_REGISTRATION_SOURCES)
  rpk_add_module(registration SOURCES ${RPK_REGISTRATION_SOURCES} PUBLIC_DEPS rpk_core rpk_search rpk_features)
endif()
