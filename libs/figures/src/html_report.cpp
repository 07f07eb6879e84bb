#include "fvg/figures/html_report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "embedded_assets.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"

namespace fvg {

std::string ThreeJsVersion() { return FVG_THREE_VERSION; }

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string JsonCellText(const Json& value) {
  if (value.is_null()) return "";
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_integer() || value.is_number_unsigned()) return value.dump();
  if (value.is_number_float()) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.6g", value.get<double>());
    return buffer;
  }
  if (value.is_array() && value.size() <= 4) {
    // Short numeric vectors (positions, normals) read better as "(a, b, c)".
    std::string out = "(";
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i) out += ", ";
      out += JsonCellText(value[i]);
    }
    return out + ")";
  }
  return value.dump();
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

void HtmlReport::AddSection(const std::string& heading) {
  const std::string id = "s" + std::to_string(sections_.size() + 1);
  sections_.emplace_back(id, heading);
  body_ += "<h2 id=\"" + id + "\">" + HtmlEscape(heading) + "</h2>\n";
}
void HtmlReport::AddSubsection(const std::string& heading) { body_ += "<h3>" + HtmlEscape(heading) + "</h3>\n"; }
void HtmlReport::AddParagraph(const std::string& text) { body_ += "<p>" + HtmlEscape(text) + "</p>\n"; }
void HtmlReport::AddPreformatted(const std::string& text) { body_ += "<pre>" + HtmlEscape(text) + "</pre>\n"; }
void HtmlReport::AddRawHtml(const std::string& html) { body_ += html + "\n"; }

void HtmlReport::AddTable(const Json& table, const std::string& caption, bool header_row,
                          const std::vector<std::string>& column_order) {
  std::ostringstream html;
  html << "<table>\n";
  if (!caption.empty()) html << "<caption>" << HtmlEscape(caption) << "</caption>\n";
  auto cell = [&](const char* tag, const std::string& text) {
    html << "<" << tag << ">" << HtmlEscape(text) << "</" << tag << ">";
  };
  if (table.is_object()) {
    html << "<tr><th>key</th><th>value</th></tr>\n";
    for (auto it = table.begin(); it != table.end(); ++it) {
      html << "<tr>";
      cell("td", it.key());
      cell("td", JsonCellText(it.value()));
      html << "</tr>\n";
    }
  } else if (table.is_array() && !table.empty() && table.front().is_object()) {
    std::vector<std::string> columns = column_order;
    for (const auto& row : table) {
      Require(row.is_object(), "HtmlReport::AddTable: mixed rows (expected objects)");
      for (auto it = row.begin(); it != row.end(); ++it)
        if (std::find(columns.begin(), columns.end(), it.key()) == columns.end())
          columns.push_back(it.key());
    }
    html << "<tr>";
    for (const auto& c : columns) cell("th", c);
    html << "</tr>\n";
    for (const auto& row : table) {
      html << "<tr>";
      for (const auto& c : columns) cell("td", row.contains(c) ? JsonCellText(row[c]) : "");
      html << "</tr>\n";
    }
  } else if (table.is_array()) {
    bool first = true;
    for (const auto& row : table) {
      Require(row.is_array(), "HtmlReport::AddTable: expected an array of arrays or of objects");
      html << "<tr>";
      for (const auto& v : row) cell(first && header_row ? "th" : "td", JsonCellText(v));
      html << "</tr>\n";
      first = false;
    }
  } else {
    throw Error("HtmlReport::AddTable: a table must be a JSON object or array");
  }
  html << "</table>\n";
  body_ += html.str();
}

namespace {
void CheckRelative(const std::string& path) {
  Require(!path.empty() && std::filesystem::path(path).is_relative(),
          "HtmlReport: image path '" + path + "' must be relative to the report");
}
}  // namespace

void HtmlReport::AddImage(const std::string& relative_path, const std::string& caption, int width_px) {
  CheckRelative(relative_path);
  std::string img = "<img src=\"" + HtmlEscape(relative_path) + "\" alt=\"" + HtmlEscape(caption) + "\"";
  if (width_px > 0) img += " width=\"" + std::to_string(width_px) + "\"";
  img += ">";
  body_ += "<figure>" + img;
  if (!caption.empty()) body_ += "<figcaption>" + HtmlEscape(caption) + "</figcaption>";
  body_ += "</figure>\n";
}

void HtmlReport::AddImageRow(const std::vector<std::string>& relative_paths,
                             const std::vector<std::string>& captions, int width_px) {
  body_ += "<div class=\"row\">\n";
  for (std::size_t i = 0; i < relative_paths.size(); ++i)
    AddImage(relative_paths[i], i < captions.size() ? captions[i] : "", width_px);
  body_ += "</div>\n";
}

void HtmlReport::AddFigure(const std::string& relative_png, const std::string& caption,
                           const std::vector<std::string>& relative_links, int width_px) {
  CheckRelative(relative_png);
  std::string img = "<img src=\"" + HtmlEscape(relative_png) + "\" alt=\"" + HtmlEscape(caption) + "\"";
  if (width_px > 0) img += " width=\"" + std::to_string(width_px) + "\"";
  img += ">";
  body_ += "<figure>" + img + "<figcaption>" + HtmlEscape(caption);
  std::string links;
  for (const std::string& link : relative_links) {
    if (link.empty()) continue;
    CheckRelative(link);
    const std::string ext = std::filesystem::path(link).extension().string();
    links += std::string(links.empty() ? "" : ", ") + "<a href=\"" + HtmlEscape(link) + "\">" +
             HtmlEscape(ext.empty() ? link : ext.substr(1)) + "</a>";
  }
  if (!links.empty()) body_ += " <span class=\"links\">[" + links + "]</span>";
  body_ += "</figcaption></figure>\n";
}

namespace {
// JSON inside <script>: "</" would end the element, so it is written "<\/" (the same string).
std::string ScriptSafeJson(const Json& json) {
  const std::string text = json.dump();
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}
}  // namespace

void HtmlReport::AddViewer3D(const std::vector<Scene3D>& scenes, const std::string& caption, int height_px) {
  Require(!scenes.empty(), "HtmlReport::AddViewer3D: no scene");
  const std::string id = "fvg-viewer-" + std::to_string(viewers_++);
  body_ += "<figure class=\"fvg-viewer-figure\"><div class=\"fvg-viewer\" id=\"" + id + "\" style=\"--fvg-h:" +
           std::to_string(std::max(240, height_px)) +
           "px\"><div class=\"fvg-viewer-message\">3D view: loading (it needs JavaScript and WebGL)</div></div>\n";
  for (const Scene3D& scene : scenes)
    body_ += "<script type=\"application/json\" class=\"fvg-scene\" data-viewer=\"" + id + "\">" +
             ScriptSafeJson(scene.ToJson()) + "</script>\n";
  if (!caption.empty()) body_ += "<figcaption>" + HtmlEscape(caption) + "</figcaption>";
  body_ += "</figure>\n";
}

std::string HtmlReport::Html() const {
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
      HtmlEscape(title_) +
      "</title>\n<style>\n"
      "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}\n"
      "table{border-collapse:collapse;margin:0.8em 0}\n"
      "th,td{border:1px solid #ccc;padding:3px 8px;text-align:left;font-size:0.9em}\n"
      "th{background:#f0f0f0}\ncaption{font-weight:bold;text-align:left;padding:4px 0}\n"
      "figure{display:inline-block;margin:0.5em 1em 0.5em 0;vertical-align:top}\n"
      "figcaption{font-size:0.85em;color:#555;max-width:720px}\n"
      "img{max-width:100%;border:1px solid #ddd}\n.row{display:flex;flex-wrap:wrap}\n"
      "pre{background:#f7f7f7;padding:0.6em;overflow-x:auto}\n"
      "nav.toc{font-size:0.9em;margin:0 0 1em}nav.toc a{margin-right:1em}\n"
      ".links{font-size:0.9em}\n"
      "figure.fvg-viewer-figure{display:block;margin:0.8em 0}\n"
      ".fvg-viewer{border:1px solid #ccc;background:#fff}\n"
      ".fvg-viewer-message{padding:1em;color:#555}\n"
      ".fvg-viewer-bar{display:flex;gap:0.6em;align-items:center;padding:4px 6px;border-bottom:1px solid #eee;"
      "font-size:0.85em}\n"
      ".fvg-viewer-hint{color:#777}\n"
      ".fvg-viewer-main{display:flex;height:var(--fvg-h,560px)}\n"
      ".fvg-viewer-canvas{flex:1;min-width:0;position:relative}\n"
      ".fvg-viewer-canvas canvas{display:block}\n"
      ".fvg-viewer-layers{width:230px;overflow-y:auto;padding:6px;border-left:1px solid #eee;font-size:0.85em}\n"
      ".fvg-viewer-layers label{display:flex;align-items:center;gap:4px;margin:2px 0}\n"
      ".fvg-swatch{display:inline-block;width:14px;height:10px;border:1px solid #999}\n"
      ".fvg-viewer-colorbar{display:flex;align-items:center;gap:6px;padding:4px 6px;font-size:0.85em}\n"
      ".fvg-cb-ramp{display:inline-block;width:220px;height:12px;border:1px solid #999}\n"
      "</style>\n</head>\n<body>\n<h1>" +
      HtmlEscape(title_) + "</h1>\n";
  if (sections_.size() > 1) {
    html += "<nav class=\"toc\">";
    for (const auto& [id, heading] : sections_) html += "<a href=\"#" + id + "\">" + HtmlEscape(heading) + "</a>";
    html += "</nav>\n";
  }
  html += body_;
  if (viewers_ > 0) {
    // three.js as classic scripts (they define the global THREE), then the viewer. Inline
    // scripts run from file://, where a page may not load script or module files from disk.
    auto script = [&](std::string_view text) {
      html += "<script>\n";
      html += text;
      html += "\n</script>\n";
    };
    html += "<!-- three.js " FVG_THREE_VERSION " (Debian libjs-three; MIT licence, (c) three.js authors; "
            "https://threejs.org) -->\n";
    script(figures_detail::ThreeJs());
    script(figures_detail::OrbitControlsJs());
    html += "<script>\n";
    html += figures_detail::ViewerJs();
    html += "</script>\n";
  }
  return html + "</body>\n</html>\n";
}

void HtmlReport::Write(const std::filesystem::path& path) const { WriteFileAtomic(path, Html()); }

}  // namespace fvg
