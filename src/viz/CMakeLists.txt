# rpk::viz: PNG renders of clouds and meshes, Cairo plots (PNG / SVG), the browser viewer page.
# Only apps link it (DESIGN: viz <- apps only).
find_package(PkgConfig REQUIRED)
pkg_check_modules(RPK_CAIRO REQUIRED IMPORTED_TARGET cairo)

# three.js comes from npm (web/package.json, installed into web/node_modules by scripts/install-deps.sh) and is
# compiled into the library, so the viewer page needs no network. node_modules is never committed.
set(RPK_VIEWER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
set(RPK_NPM_DIR ${PROJECT_SOURCE_DIR}/web)
set(RPK_THREE_CORE ${RPK_NPM_DIR}/node_modules/three/build/three.core.js)
set(RPK_THREE_MODULE ${RPK_NPM_DIR}/node_modules/three/build/three.module.js)
if(NOT EXISTS ${RPK_THREE_CORE} OR NOT EXISTS ${RPK_THREE_MODULE})
  message(FATAL_ERROR "rpk viz: three.js is missing (${RPK_THREE_MODULE}).\n"
                      "Run scripts/install-deps.sh (it runs 'npm ci --prefix web') and configure again.")
endif()
set(RPK_VIEWER_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp)
add_custom_command(
  OUTPUT ${RPK_VIEWER_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DTHREE_CORE=${RPK_THREE_CORE} -DTHREE_MODULE=${RPK_THREE_MODULE}
          -DVIEWER_HTML=${RPK_VIEWER_DIR}/viewer.html -DVIEWER_JS=${RPK_VIEWER_DIR}/viewer.js
          -DOUTPUT=${RPK_VIEWER_ASSETS_CPP} -P ${RPK_VIEWER_DIR}/embed_assets.cmake
  DEPENDS ${RPK_THREE_CORE} ${RPK_THREE_MODULE} ${RPK_VIEWER_DIR}/viewer.html ${RPK_VIEWER_DIR}/viewer.js
          ${RPK_VIEWER_DIR}/embed_assets.cmake
  COMMENT "Embedding three.js and the viewer page into rpk_viz"
  VERBATIM)

rpk_add_module(viz
  SOURCES
    color_map.cpp
    render_camera.cpp
    render.cpp
    plot.cpp
    plot_builders.cpp
    viewer_page.cpp
    http_server.cpp
    internal/overlay.cpp
    internal/cairo_canvas.cpp
    internal/svg_canvas.cpp
    ${RPK_VIEWER_ASSETS_CPP}
  PUBLIC_DEPS rpk_core
  PRIVATE_DEPS rpk_io PkgConfig::RPK_CAIRO nlohmann_json::nlohmann_json)
