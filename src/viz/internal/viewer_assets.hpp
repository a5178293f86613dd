#pragma once
// Text assets of the browser viewer, compiled into the library by src/viz/viewer/embed_assets.cmake:
// three.js (from the npm package, bundled into one classic script), the page template and our script.
namespace rpk::viz::internal {

const char* viewer_three_js();
/// Page with the placeholders @TITLE@, @DATA@, @THREE_JS@ and @VIEWER_JS@.
const char* viewer_html_template();
const char* viewer_js();

}  // namespace rpk::viz::internal
