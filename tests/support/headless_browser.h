#pragma once
// Test support: a page opened from file:// in Debian's chromium, headless (WebGL by SwiftShader,
// the software renderer), giving back what a reader would see: the DOM after the page's scripts
// ran, a screenshot of the window, and every console message the page logged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace fvg::testing {

// $FVG_CHROMIUM, else /usr/bin/chromium (scripts/install-deps.sh installs it); empty when absent.
inline std::filesystem::path ChromiumPath() {
  if (const char* env = std::getenv("FVG_CHROMIUM"); env != nullptr && *env != '\0') return env;
  const std::filesystem::path debian = "/usr/bin/chromium";
  return std::filesystem::exists(debian) ? debian : std::filesystem::path();
}

struct BrowserPage {
  int exit_code = -1;
  std::string dom;                    // document.documentElement.outerHTML after load
  std::vector<std::string> console;   // console messages (log, warn, error) and uncaught errors
  cv::Mat screenshot;                 // BGR, window_width x window_height
  std::string log;                    // chromium's stderr, for failure messages
};

// Opens `html` (a file) in a window of the given size; `work` receives the profile and outputs.
inline BrowserPage OpenInHeadlessChromium(const std::filesystem::path& chromium, const std::filesystem::path& html,
                                          const std::filesystem::path& work, int window_width, int window_height) {
  namespace fs = std::filesystem;
  fs::create_directories(work / "profile");
  const fs::path dom = work / "dom.html", shot = work / "screenshot.png", log = work / "chromium.log";
  const std::string executable = chromium.string();  // an lvalue: GCC 12's -Wrestrict misfires on "'" + rvalue
  const std::string command =
      "'" + executable + "' --headless --no-sandbox --no-first-run --disable-extensions" +
      " --use-angle=swiftshader --enable-unsafe-swiftshader --enable-logging=stderr --v=0" +
      " --user-data-dir='" + (work / "profile").string() + "' --window-size=" + std::to_string(window_width) + "," +
      std::to_string(window_height) + " --screenshot='" + shot.string() + "' --dump-dom 'file://" +
      fs::absolute(html).string() + "' >'" + dom.string() + "' 2>'" + log.string() + "'";
  BrowserPage page;
  page.exit_code = std::system(command.c_str());
  auto slurp = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  };
  page.dom = slurp(dom);
  page.log = slurp(log);
  // chromium writes each console message to stderr as "...:CONSOLE:<line>] "<message>", source: ...".
  std::istringstream lines(page.log);
  for (std::string line; std::getline(lines, line);)
    if (line.find(":CONSOLE") != std::string::npos) page.console.push_back(line);
  if (fs::exists(shot)) page.screenshot = cv::imread(shot.string(), cv::IMREAD_COLOR);
  return page;
}

// The attributes of the first start tag in `dom` whose id is `id` (or of <html> for "html").
inline std::map<std::string, std::string> TagAttributes(const std::string& dom, const std::string& id) {
  const std::regex tag_pattern(id == "html" ? std::string("<html[^>]*>") : "<[a-z]+ [^>]*id=\"" + id + "\"[^>]*>");
  std::smatch tag;
  std::map<std::string, std::string> attributes;
  if (!std::regex_search(dom, tag, tag_pattern)) return attributes;
  const std::string text = tag.str();
  const std::regex attribute_pattern("([a-z0-9-]+)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), attribute_pattern); it != std::sregex_iterator(); ++it)
    attributes[(*it)[1].str()] = (*it)[2].str();
  return attributes;
}

// Fraction of the pixels of `canvas` (BGR) that differ from the viewer's white background.
inline double DrawnFraction(const cv::Mat& canvas) {
  std::size_t drawn = 0;
  for (int r = 0; r < canvas.rows; ++r)
    for (int c = 0; c < canvas.cols; ++c) {
      const cv::Vec3b p = canvas.at<cv::Vec3b>(r, c);
      drawn += std::min({p[0], p[1], p[2]}) < 240;
    }
  return canvas.total() > 0 ? static_cast<double>(drawn) / canvas.total() : 0.0;
}

// The checks every report page must pass: chromium exited cleanly, no console message, the
// viewer script ran with no uncaught error, and the view's canvas, inside the window, is not
// blank (over 1% of its pixels drawn). Returns the attributes of the 3D view `view_id`
// (empty, with a failure recorded, when it did not draw).
inline std::map<std::string, std::string> CheckReportPage(const BrowserPage& page, const std::string& view_id) {
  EXPECT_EQ(page.exit_code, 0) << page.log;
  EXPECT_TRUE(page.console.empty()) << page.console.front();
  const auto root = TagAttributes(page.dom, "html");
  if (!root.count("data-fvg-errors")) {
    ADD_FAILURE() << "the viewer script did not run:\n" << page.log;
    return {};
  }
  EXPECT_EQ(root.at("data-fvg-errors"), "0")
      << (root.count("data-fvg-error-messages") ? root.at("data-fvg-error-messages") : "");
  const auto view = TagAttributes(page.dom, view_id);
  if (!view.count("data-rendered")) {
    ADD_FAILURE() << view_id << " did not draw: " << (view.count("data-error") ? view.at("data-error") : "no such view");
    return {};
  }
  EXPECT_GE(std::stoi(view.at("data-rendered")), 1);
  // The canvas in the screenshot holds a drawing, not only the viewer's white background.
  int x = 0, y = 0, w = 0, h = 0;
  if (!view.count("data-rect") || std::sscanf(view.at("data-rect").c_str(), "%d,%d,%d,%d", &x, &y, &w, &h) != 4 ||
      w <= 0 || h <= 0) {
    ADD_FAILURE() << view_id << " has no data-rect";
    return {};
  }
  if (page.screenshot.empty() || x < 0 || y < 0 || x + w > page.screenshot.cols || y + h > page.screenshot.rows) {
    ADD_FAILURE() << view_id << " (" << view.at("data-rect") << ") is not inside the screenshot";
    return {};
  }
  EXPECT_GT(DrawnFraction(page.screenshot(cv::Rect(x, y, w, h))), 0.01) << view_id << ": the canvas is blank";
  return view;
}

}  // namespace fvg::testing
