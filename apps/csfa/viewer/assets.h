#pragma once
// Files compiled into the csfa binary by cmake/csfaEmbedText.cmake (see apps/CMakeLists.txt).
#include <string>

namespace csfa::cli::viewer {

std::string threeJs();     // vendor/three.min.js: three.js + OrbitControls, defines the global THREE
std::string viewerJs();    // viewer.js: draws the scan embedded in the page
std::string viewerHtml();  // viewer.html: the page, with @TITLE@, @DATA@, @THREE@ and @VIEWER@ markers

}  // namespace csfa::cli::viewer
