#pragma once
// A self-contained HTML report: headings (with a table of contents), paragraphs, tables built
// from JSON, figures by relative path (the PNG shown, its SVG and CSV linked; the files stay
// beside the report) and interactive 3D views (Scene3D; three.js and the geometry are inlined, so
// the one file works from file:// without a network). Written atomically.
#include <filesystem>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/figures/scene3d.h"

namespace fvg {

class HtmlReport {
 public:
  explicit HtmlReport(std::string title);

  void AddSection(const std::string& heading);     // <h2>, listed in the table of contents
  void AddSubsection(const std::string& heading);  // <h3>
  void AddParagraph(const std::string& text);      // escaped
  void AddPreformatted(const std::string& text);   // <pre>, escaped
  // Tables from JSON:
  //  - an array of objects: one row per object, columns = union of keys in first-seen order;
  //  - an object: two columns (key, value); nested values are shown as compact JSON;
  //  - an array of arrays: rows as given, the first row used as the header when `header_row`.
  // Numbers are printed with up to 6 significant digits. Json objects keep their keys sorted,
  // so for an array of objects `columns` (when given) fixes the column order (other keys follow).
  void AddTable(const Json& table, const std::string& caption = "", bool header_row = true,
                const std::vector<std::string>& columns = {});
  // <figure><img src="relative_path"><figcaption>caption</figcaption></figure>; the path must be
  // relative (checked) so the folder can be moved as a whole.
  void AddImage(const std::string& relative_path, const std::string& caption = "",
                int width_px = 0);
  // A row of images side by side.
  void AddImageRow(const std::vector<std::string>& relative_paths,
                   const std::vector<std::string>& captions, int width_px = 0);
  // A figure: the image, its caption and links to the other files of the same figure (its SVG and
  // CSV, relative paths; e.g. from Figure::SaveAll).
  void AddFigure(const std::string& relative_png, const std::string& caption,
                 const std::vector<std::string>& relative_links = {}, int width_px = 0);
  // An interactive 3D view of one scene, or of several with a selector (one WebGL canvas for all
  // of them). The first view added also inlines three.js (~0.8 MB) and the viewer script.
  void AddViewer3D(const std::vector<Scene3D>& scenes, const std::string& caption = "", int height_px = 560);
  bool has_viewer() const { return viewers_ > 0; }
  // Raw HTML (caller escapes).
  void AddRawHtml(const std::string& html);

  std::string Html() const;
  void Write(const std::filesystem::path& path) const;

 private:
  std::string title_;
  std::string body_;
  std::vector<std::pair<std::string, std::string>> sections_;  // id, heading
  int viewers_ = 0;
};

// The version of the three.js build inlined into reports.
std::string ThreeJsVersion();

// Escapes &, <, >, " and '.
std::string HtmlEscape(const std::string& text);
// A JSON scalar as a cell string (strings unquoted, numbers with 6 significant digits).
std::string JsonCellText(const Json& value);

}  // namespace fvg
