#pragma once
// A small self-contained HTML report: headings, paragraphs, tables built from JSON and images
// embedded by relative path (the PNGs stay beside the report). Written atomically.
#include <filesystem>
#include <string>
#include <vector>

#include "fvg/core/json.h"

namespace fvg {

class HtmlReport {
 public:
  explicit HtmlReport(std::string title);

  void AddSection(const std::string& heading);     // <h2>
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
  // Raw HTML (caller escapes).
  void AddRawHtml(const std::string& html);

  std::string Html() const;
  void Write(const std::filesystem::path& path) const;

 private:
  std::string title_;
  std::string body_;
};

// Escapes &, <, >, " and '.
std::string HtmlEscape(const std::string& text);
// A JSON scalar as a cell string (strings unquoted, numbers with 6 significant digits).
std::string JsonCellText(const Json& value);

}  // namespace fvg
