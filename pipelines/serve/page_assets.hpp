#pragma once
// The labeling page's files (page/index.html, page/app.js, page/style.css), compiled into the
// binary by CMake (embed_page.cmake writes page_assets_data.cpp), so `explica serve` needs no
// files beside it.
#include <string_view>

namespace explica::pipelines::serve {

struct PageAsset {
  std::string_view path;          // "/index.html", "/app.js", "/style.css"
  std::string_view content_type;  // "text/html; charset=utf-8", ...
  std::string_view content;
};

// nullptr for a path the page does not have.
const PageAsset* page_asset(std::string_view path);

}  // namespace explica::pipelines::serve
