// Mesh IO through CGAL's polygon-soup readers/writers (PLY, OBJ, STL; OFF read by our own reader
// below, written by CGAL); point clouds through
// a small vertex-only PLY reader/writer of our own, because CGAL's Point_set_3 reader needs every
// property's C++ type known in advance and our clouds carry arbitrary named properties.
#include "fvg/io/mesh_io.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"

namespace fvg {
namespace fs = std::filesystem;
using CgalKernel = CGAL::Simple_cartesian<double>;

Eigen::Vector3d TriangleMesh::BoundingMin() const {
  Eigen::Vector3d m = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (const auto& v : vertices) m = m.cwiseMin(v);
  return m;
}

Eigen::Vector3d TriangleMesh::BoundingMax() const {
  Eigen::Vector3d m = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  for (const auto& v : vertices) m = m.cwiseMax(v);
  return m;
}

double TriangleMesh::SignedVolume() const {
  double six_v = 0;
  for (const auto& f : faces) six_v += vertices[f[0]].dot(vertices[f[1]].cross(vertices[f[2]]));
  return six_v / 6.0;
}

double TriangleMesh::SurfaceArea() const {
  double a = 0;
  for (const auto& f : faces)
    a += 0.5 * (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]).norm();
  return a;
}

std::size_t TriangleMesh::CountNonManifoldOrBoundaryEdges() const {
  std::unordered_map<std::uint64_t, int> count;
  count.reserve(faces.size() * 3);
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) {
      std::uint64_t a = static_cast<std::uint32_t>(f[k]), b = static_cast<std::uint32_t>(f[(k + 1) % 3]);
      if (a > b) std::swap(a, b);
      ++count[(a << 32) | b];
    }
  std::size_t bad = 0;
  for (const auto& [edge, n] : count)
    if (n != 2) ++bad;
  return bad;
}

void TriangleMesh::Transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  for (auto& v : vertices) v = rotation * v + translation;
}

namespace {
std::string LowerExtension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

bool IsMeshExtension(const std::string& e) { return e == ".ply" || e == ".obj" || e == ".off" || e == ".stl"; }

int PlyTypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

void RequireCountWithinLimits(const std::string& where, double vertices, double faces) {
  if (!limits::kMeshVertices.Allows(vertices)) throw Error(where + ": " + limits::kMeshVertices.Message(vertices));
  if (!limits::kMeshFaces.Allows(faces)) throw Error(where + ": " + limits::kMeshFaces.Message(faces));
}

[[noreturn]] void ThrowTooShort(const std::string& where, const std::string& element, double count, double need,
                                std::uint64_t have) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "header declares %.0f %s, which need at least %.0f bytes, but the file has %llu",
                count, element.c_str(), need, static_cast<unsigned long long>(have));
  throw Error(where + ": " + buffer + " (truncated or corrupt)");
}

// Checks the element counts a PLY or OFF header (or a binary STL's triangle count) declares
// against the file's size and the limits, before a reader allocates for them.
void CheckMeshHeader(const fs::path& path, const std::string& ext, std::uint64_t size) {
  const std::string where = path.string();
  std::ifstream in(path, std::ios::binary);
  std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(size, 1 << 16)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (ext == ".ply") {
    // CGAL's PLY reader trusts the header: a property outside an element, an unknown type, or a
    // vertex element without x, y, z lead it into undefined behaviour (found by fuzzing). So the
    // header is validated here, completely, and CGAL only ever sees well-formed ones.
    std::istringstream lines(head);
    std::string line, format;
    double need = 0, vertices = 0, faces = 0;
    std::size_t header_bytes = 0;
    std::string element;
    double count = 0, record_min = 0;
    std::vector<std::string> names, types;  // the current element's scalar properties
    bool face_has_indices = false;
    auto close_element = [&](const std::string& here) {
      if (element.empty()) return;
      need += count * record_min;
      if (element == "vertex") {
        vertices += count;
        // (CGAL reads the coordinates as float or double only, whatever their declared type)
        for (const char* c : {"x", "y", "z"}) {
          const auto it = std::find(names.begin(), names.end(), c);
          if (it == names.end()) throw Error(here + ": the PLY vertex element has no scalar property '" + c + "'");
          const std::string& t = types[static_cast<std::size_t>(it - names.begin())];
          if (t != "float" && t != "float32" && t != "double" && t != "float64")
            throw Error(here + ": the PLY vertex property '" + c + "' is " + t + " (expected float or double)");
        }
      } else if (element == "face") {
        faces += count;
        if (count > 0 && !face_has_indices)
          throw Error(here + ": the PLY face element has no list property vertex_indices (or vertex_index)");
      }
    };
    int line_number = 0;
    while (std::getline(lines, line)) {
      ++line_number;
      header_bytes += line.size() + 1;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream words(line);
      std::string word;
      words >> word;
      const std::string here = where + ":" + std::to_string(line_number);
      if (line_number == 1) {
        if (line != "ply") throw Error(here + ": not a PLY file (missing 'ply' magic)");
      } else if (word == "format") {
        std::string version;
        words >> format >> version;
        if ((format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") ||
            version != "1.0")
          throw Error(here + ": unsupported PLY format line '" + line +
                      "' (ascii, binary_little_endian or binary_big_endian, version 1.0)");
      } else if (word.empty() || word == "comment" || word == "obj_info") {
      } else if (format.empty()) {
        throw Error(here + ": the PLY format line must come before '" + word + "'");
      } else if (word == "element") {
        close_element(here);
        words >> element >> count;
        // CGAL's reader accepts a malformed element line and then files the next properties
        // under no element.
        if (!words || !(count >= 0) || count != std::floor(count))
          throw Error(here + ": malformed PLY element line '" + line + "'");
        record_min = 0;
        names.clear();
        types.clear();
        face_has_indices = false;
      } else if (word == "property") {
        if (element.empty()) throw Error(here + ": PLY property line before any element line");
        std::string type, name;
        words >> type;
        const bool ascii = format == "ascii";
        if (type == "list") {  // count type, item type, name: at least the count
          std::string count_type, item_type;
          words >> count_type >> item_type >> name;
          if (PlyTypeSize(count_type) == 0 || PlyTypeSize(item_type) == 0 || name.empty() ||
              count_type == "float" || count_type == "double" || count_type == "float32" || count_type == "float64")
            throw Error(here + ": malformed PLY list property '" + line + "'");
          // CGAL allocates a list's items from its count before reading them: a 4-byte count lets
          // one record ask for gigabytes (found by fuzzing), so counts are at most 2 bytes.
          if (PlyTypeSize(count_type) > 2)
            throw Error(here + ": PLY list count type " + count_type +
                        " is not supported (lists of at most 65535 items: write the count as uchar or ushort)");
          if (name == "vertex_indices" || name == "vertex_index") face_has_indices = true;
          record_min += ascii ? 2 : PlyTypeSize(count_type);
        } else {
          words >> name;
          if (PlyTypeSize(type) == 0 || name.empty())
            throw Error(here + ": malformed PLY property line '" + line + "' (unknown type or no name)");
          names.push_back(name);
          types.push_back(type);
          record_min += ascii ? 2 : PlyTypeSize(type);
        }
      } else if (word == "end_header") {
        close_element(here);
        // (ascii: the last line may lack its newline)
        if (need > static_cast<double>(size - std::min<std::uint64_t>(size, header_bytes)) + (format == "ascii" ? 1 : 0))
          ThrowTooShort(where, "elements", vertices + faces, need, size);
        RequireCountWithinLimits(where, vertices, faces);
        return;
      } else {
        throw Error(here + ": unknown PLY header line '" + line + "'");
      }
    }
    throw Error(where + ": PLY header has no end_header line within its first " + std::to_string(head.size()) +
                " bytes");
  } else if (ext == ".off") {
    std::istringstream words(head);
    std::string magic;
    words >> magic;
    if (magic.find("OFF") == std::string::npos) return;
    // Skip comments up to the counts.
    std::string token;
    double counts[2] = {0, 0};
    int found = 0;
    while (found < 2 && words >> token) {
      if (token[0] == '#') {
        std::string rest;
        std::getline(words, rest);
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (*end != '\0' || !(v >= 0)) return;
      counts[found++] = v;
    }
    if (found < 2) return;
    // ASCII: at least "0 0 0" and a separator per vertex, "3 0 0 0" and one per face.
    const double need = 6 * counts[0] + 8 * counts[1] - 1;
    if (magic.find("BINARY") == std::string::npos && need > static_cast<double>(size))
      ThrowTooShort(where, "vertices and faces", counts[0] + counts[1], need, size);
    RequireCountWithinLimits(where, counts[0], counts[1]);
  } else if (ext == ".stl") {
    std::size_t first = head.find_first_not_of(" \t\r\n");
    const bool ascii_magic = first != std::string::npos && head.compare(first, 5, "solid") == 0;
    if (size < 84) return;
    std::uint32_t triangles = 0;
    std::memcpy(&triangles, head.data() + 80, 4);
    const double need = 84.0 + 50.0 * triangles;
    if (!ascii_magic && need > static_cast<double>(size)) ThrowTooShort(where, "triangles", triangles, need, size);
    if (!ascii_magic) RequireCountWithinLimits(where, 3.0 * triangles, triangles);
  }
}
// ASCII OFF (Geomview / Princeton: an optional [ST][C][N]OFF keyword, the counts, one vertex and
// one face per line, '#' comments). Our own reader rather than CGAL's, whose OFF scanner reads
// out of bounds on colour records it was not asked to keep (found by fuzzing). Per vertex only
// the first three numbers are read (normals, colours and texture coordinates follow them); per
// face the vertex count and the indices (a colour may follow).
void ReadOffSoup(const fs::path& path, std::vector<CgalKernel::Point_3>* points,
                 std::vector<std::vector<std::size_t>>* polygons) {
  const std::string where = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(where + ": cannot open");
  std::string line;
  int line_number = 0;
  // The next line with content (comments stripped), or false at the end of the file.
  auto next = [&](std::istringstream* words) {
    while (std::getline(in, line)) {
      ++line_number;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      words->clear();
      words->str(line);
      return true;
    }
    return false;
  };
  auto here = [&] { return where + ":" + std::to_string(line_number); };
  std::istringstream words;
  if (!next(&words)) throw Error(where + ": empty OFF file");
  std::string first;
  words >> first;
  if (first.size() >= 3 && first.compare(first.size() - 3, 3, "OFF") == 0) {
    const std::string prefix = first.substr(0, first.size() - 3);
    if (prefix.find('4') != std::string::npos || prefix.find('n') != std::string::npos)
      throw Error(here() + ": " + first + " (4D or n-dimensional OFF) is not supported; expected 3D OFF");
    for (char c : prefix)
      if (c != 'S' && c != 'T' && c != 'C' && c != 'N')
        throw Error(here() + ": unknown OFF keyword '" + first + "'");
    std::string rest;
    if (words >> rest) {
      if (rest == "BINARY") throw Error(here() + ": binary OFF is not supported (write it as ASCII OFF, PLY or STL)");
      words.clear();
      words.str(line.substr(line.find(first) + first.size()));  // the counts may follow on the same line
    } else if (!next(&words)) {
      throw Error(where + ": OFF file ends before its vertex and face counts");
    }
  } else {
    words.clear();
    words.str(line);  // no keyword: the counts come first
  }
  long long nv = -1, nf = -1;
  if (!(words >> nv >> nf) || nv < 0 || nf < 0)
    throw Error(here() + ": expected the vertex and face counts ('V F E')");
  RequireCountWithinLimits(where, static_cast<double>(nv), static_cast<double>(nf));
  points->reserve(static_cast<std::size_t>(std::min<long long>(nv, 1 << 20)));
  for (long long i = 0; i < nv; ++i) {
    if (!next(&words)) throw Error(where + ": OFF file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    double x, y, z;
    if (!(words >> x >> y >> z)) throw Error(here() + ": vertex " + std::to_string(i) + ": expected three coordinates");
    points->emplace_back(x, y, z);
  }
  polygons->reserve(static_cast<std::size_t>(std::min<long long>(nf, 1 << 20)));
  for (long long i = 0; i < nf; ++i) {
    if (!next(&words)) throw Error(where + ": OFF file ends after " + std::to_string(i) + " of " + std::to_string(nf) + " faces");
    long long n = 0;
    if (!(words >> n) || n < 0 || n > 1000000)
      throw Error(here() + ": face " + std::to_string(i) + ": expected its vertex count (0..1000000)");
    std::vector<std::size_t> face(static_cast<std::size_t>(n));
    for (long long k = 0; k < n; ++k) {
      long long index = -1;
      if (!(words >> index) || index < 0 || index >= nv)
        throw Error(here() + ": face " + std::to_string(i) + ": vertex index " + std::to_string(k) +
                    " is missing or not in 0.." + std::to_string(nv - 1));
      face[static_cast<std::size_t>(k)] = static_cast<std::size_t>(index);
    }
    polygons->push_back(std::move(face));
  }
}

}  // namespace

TriangleMesh ReadMesh(const fs::path& path) {
  return NameFailures(path.string(), [&] {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": mesh file not found");
  const std::string ext = LowerExtension(path);
  if (!IsMeshExtension(ext)) throw Error(path.string() + ": unknown mesh format (expected .ply, .obj, .off or .stl)");
  const std::uint64_t size = RequireRegularFile(path);
  if (!limits::kFileBytes.Allows(static_cast<double>(size)))
    throw Error(path.string() + ": " + limits::kFileBytes.Message(static_cast<double>(size)));
  CheckMeshHeader(path, ext, size);
  std::vector<CgalKernel::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  try {
    if (ext == ".off") {
      ReadOffSoup(path, &points, &polygons);
      ok = true;
    } else {
      ok = CGAL::IO::read_polygon_soup(path.string(), points, polygons, CGAL::parameters::verbose(false));
    }
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw Error(path.string() + ": out of memory while reading the mesh");
  } catch (const std::exception& e) {
    throw Error(path.string() + ": cannot read mesh: " + e.what());
  }
  if (!ok) throw Error(path.string() + ": cannot read mesh (malformed " + ext + " file)");
  if (polygons.empty()) throw Error(path.string() + ": mesh has no faces");
  RequireCountWithinLimits(path.string(), static_cast<double>(points.size()), static_cast<double>(polygons.size()));
  TriangleMesh mesh;
  mesh.vertices.reserve(points.size());
  for (const auto& p : points) {
    const Eigen::Vector3d v(p.x(), p.y(), p.z());
    if (!v.allFinite()) throw Error(path.string() + ": mesh has a non-finite vertex coordinate");
    if (v.cwiseAbs().maxCoeff() > kMaxCoordinate)
      throw Error(path.string() + ": mesh has a vertex coordinate beyond " + std::to_string(static_cast<long long>(kMaxCoordinate)) +
                  " (the largest fvg accepts: metres, within float range and the exact kernels' safe range)");
    mesh.vertices.push_back(v);
  }
  for (const auto& poly : polygons) {
    if (poly.size() < 3) continue;  // degenerate polygon (a line or point record)
    for (std::size_t idx : poly)
      if (idx >= points.size()) throw Error(path.string() + ": face index out of range");
    for (std::size_t k = 1; k + 1 < poly.size(); ++k)  // fan triangulation
      mesh.faces.push_back({static_cast<int>(poly[0]), static_cast<int>(poly[k]), static_cast<int>(poly[k + 1])});
  }
  if (mesh.faces.empty()) throw Error(path.string() + ": mesh has no faces with three or more vertices");
  return mesh;
  });
}

void WriteMesh(const fs::path& path, const TriangleMesh& mesh) {
  const std::string ext = LowerExtension(path);
  if (!IsMeshExtension(ext)) throw Error(path.string() + ": unknown mesh format (expected .ply, .obj, .off or .stl)");
  std::vector<CgalKernel::Point_3> points;
  points.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) polygons.push_back({std::size_t(f[0]), std::size_t(f[1]), std::size_t(f[2])});
  WriteAtomically(path, [&](const fs::path& tmp) {
    const bool binary = ext == ".ply" || ext == ".stl";
    if (!CGAL::IO::write_polygon_soup(tmp.string(), points, polygons,
                                      CGAL::parameters::use_binary_mode(binary).stream_precision(17)))
      throw Error(path.string() + ": cannot write mesh");
  });
}

// ---------------------------------------------------------------------------------------------
// Vertex-only PLY for point clouds.
namespace {

struct PlyProperty {
  std::string name;
  std::string type;  // char uchar short ushort int uint float double (and int8 ... float64 aliases)
  bool is_list = false;
};

bool IsIntegerType(const std::string& t) { return t != "float" && t != "float32" && t != "double" && t != "float64"; }

double ReadBinaryValue(const char* p, const std::string& t) {
  if (t == "char" || t == "int8") return *reinterpret_cast<const std::int8_t*>(p);
  if (t == "uchar" || t == "uint8") return *reinterpret_cast<const std::uint8_t*>(p);
  std::int16_t s; std::uint16_t us; std::int32_t i; std::uint32_t ui; float f; double d;
  if (t == "short" || t == "int16") { std::memcpy(&s, p, 2); return s; }
  if (t == "ushort" || t == "uint16") { std::memcpy(&us, p, 2); return us; }
  if (t == "int" || t == "int32") { std::memcpy(&i, p, 4); return i; }
  if (t == "uint" || t == "uint32") { std::memcpy(&ui, p, 4); return ui; }
  if (t == "float" || t == "float32") { std::memcpy(&f, p, 4); return f; }
  std::memcpy(&d, p, 8);
  return d;
}

}  // namespace

static PointCloud ReadPointCloudPlyUnchecked(const fs::path& path);

void WritePointCloudPly(const fs::path& path, const PointCloud& cloud) {
  const std::size_t n = cloud.points.size();
  Require(cloud.normals.empty() || cloud.normals.size() == n, path.string() + ": normals and points differ in number");
  for (const auto& [name, values] : cloud.int_properties)
    Require(values.size() == n, path.string() + ": property " + name + " has the wrong length");
  for (const auto& [name, values] : cloud.double_properties)
    Require(values.size() == n, path.string() + ": property " + name + " has the wrong length");
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\ncomment written by fvg\n";
  header << "element vertex " << n << "\nproperty double x\nproperty double y\nproperty double z\n";
  if (cloud.HasNormals()) header << "property double nx\nproperty double ny\nproperty double nz\n";
  for (const auto& [name, v] : cloud.int_properties) header << "property int " << name << "\n";
  for (const auto& [name, v] : cloud.double_properties) header << "property double " << name << "\n";
  header << "end_header\n";
  std::string data = header.str();
  const std::size_t record = 8 * (cloud.HasNormals() ? 6 : 3) + 4 * cloud.int_properties.size() +
                             8 * cloud.double_properties.size();
  const std::size_t offset = data.size();
  data.resize(offset + record * n);
  char* out = data.data() + offset;
  for (std::size_t i = 0; i < n; ++i) {
    auto put = [&](const void* src, std::size_t bytes) {
      std::memcpy(out, src, bytes);
      out += bytes;
    };
    put(cloud.points[i].data(), 24);
    if (cloud.HasNormals()) put(cloud.normals[i].data(), 24);
    for (const auto& [name, v] : cloud.int_properties) {
      const std::int32_t x = v[i];
      put(&x, 4);
    }
    for (const auto& [name, v] : cloud.double_properties) put(&v[i], 8);
  }
  WriteFileAtomic(path, data);
}

PointCloud ReadPointCloudPly(const fs::path& path) {
  return NameFailures(path.string(), [&] { return ReadPointCloudPlyUnchecked(path); });
}

static PointCloud ReadPointCloudPlyUnchecked(const fs::path& path) {
  const std::string text = ReadFile(path);
  const std::string where = path.string();
  std::size_t pos = 0;
  int line_no = 0;
  auto next_line = [&](std::string* line) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    *line = text.substr(pos, end - pos);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    pos = end + 1;
    ++line_no;
    return true;
  };
  std::string line;
  if (!next_line(&line) || line != "ply") throw Error(where + ":1: not a PLY file (missing 'ply' magic)");
  std::string format;
  std::size_t vertex_count = 0;
  bool in_vertex = false, seen_vertex = false;
  std::vector<PlyProperty> props;
  bool header_done = false;
  while (next_line(&line)) {
    std::istringstream s(line);
    std::string word;
    s >> word;
    const std::string here = where + ":" + std::to_string(line_no);
    if (word == "format") {
      s >> format;
      if (format != "ascii" && format != "binary_little_endian")
        throw Error(here + ": unsupported PLY format " + format + " (ascii or binary_little_endian)");
    } else if (word == "element") {
      std::string name;
      long long count = -1;
      s >> name >> count;
      if (!s || count < 0) throw Error(here + ": malformed element line");
      if (name == "vertex") {
        if (seen_vertex) throw Error(here + ": second vertex element");
        in_vertex = seen_vertex = true;
        vertex_count = static_cast<std::size_t>(count);
      } else {
        if (!seen_vertex) throw Error(here + ": element '" + name + "' before the vertex element is not supported");
        in_vertex = false;  // later elements (faces, edges) are ignored: they follow the vertices
      }
    } else if (word == "property") {
      if (!in_vertex) continue;
      PlyProperty p;
      std::string type;
      s >> type;
      if (type == "list") {
        throw Error(here + ": list properties on vertices are not supported");
      }
      p.type = type;
      s >> p.name;
      if (PlyTypeSize(p.type) == 0 || p.name.empty()) throw Error(here + ": malformed property line");
      props.push_back(p);
    } else if (word == "end_header") {
      header_done = true;
      break;
    } else if (word == "comment" || word == "obj_info" || word.empty()) {
      continue;
    } else {
      throw Error(here + ": unexpected header line '" + line + "'");
    }
  }
  if (!header_done) throw Error(where + ": PLY header has no end_header");
  if (!seen_vertex) throw Error(where + ": PLY has no vertex element");
  if (format.empty()) throw Error(where + ": PLY header has no format line");
  std::map<std::string, int> index;
  for (std::size_t k = 0; k < props.size(); ++k) index[props[k].name] = static_cast<int>(k);
  for (const char* c : {"x", "y", "z"})
    if (!index.count(c)) throw Error(where + ": PLY vertices have no '" + std::string(c) + "' property");
  const bool has_normals = index.count("nx") && index.count("ny") && index.count("nz");
  // The declared count against the bytes that follow the header and the limit, before allocating.
  const bool ascii = format == "ascii";
  std::size_t record = 0;
  for (const auto& p : props) record += ascii ? 2 : PlyTypeSize(p.type);  // ascii: "0 " at least
  if ((text.size() - std::min(pos, text.size()) + (ascii ? 1 : 0)) / record < vertex_count)  // (no final newline)
    throw Error(where + ": header declares " + std::to_string(vertex_count) + " vertices, but the file has only " +
                std::to_string(text.size()) + " bytes (truncated or corrupt)");
  if (!limits::kMeshVertices.Allows(static_cast<double>(vertex_count)))
    throw Error(where + ": " + limits::kMeshVertices.Message(static_cast<double>(vertex_count)));

  std::vector<std::vector<double>> values(props.size(), std::vector<double>(vertex_count));
  if (format == "ascii") {
    for (std::size_t i = 0; i < vertex_count; ++i) {
      if (!next_line(&line)) throw Error(where + ": file ends after " + std::to_string(i) + " of " + std::to_string(vertex_count) + " vertices");
      std::istringstream s(line);
      for (std::size_t k = 0; k < props.size(); ++k)
        if (!(s >> values[k][i])) throw Error(where + ":" + std::to_string(line_no) + ": malformed vertex line");
    }
  } else {
    const char* data = text.data() + pos;
    for (std::size_t i = 0; i < vertex_count; ++i)
      for (std::size_t k = 0; k < props.size(); ++k) {
        values[k][i] = ReadBinaryValue(data, props[k].type);
        data += PlyTypeSize(props[k].type);
      }
  }
  PointCloud cloud;
  cloud.points.resize(vertex_count);
  if (has_normals) cloud.normals.resize(vertex_count);
  for (std::size_t i = 0; i < vertex_count; ++i) {
    cloud.points[i] = {values[index["x"]][i], values[index["y"]][i], values[index["z"]][i]};
    if (!cloud.points[i].allFinite()) throw Error(where + ": vertex " + std::to_string(i) + " is not finite");
    if (cloud.points[i].cwiseAbs().maxCoeff() > kMaxCoordinate)
      throw Error(where + ": vertex " + std::to_string(i) + " has a coordinate beyond " +
                  std::to_string(static_cast<long long>(kMaxCoordinate)) + " (the largest fvg accepts)");
    if (has_normals) {
      cloud.normals[i] = {values[index["nx"]][i], values[index["ny"]][i], values[index["nz"]][i]};
      if (!cloud.normals[i].allFinite() || cloud.normals[i].cwiseAbs().maxCoeff() > kMaxCoordinate)
        throw Error(where + ": normal of vertex " + std::to_string(i) + " is not finite");
    }
  }
  for (std::size_t k = 0; k < props.size(); ++k) {
    const std::string& name = props[k].name;
    if (name == "x" || name == "y" || name == "z" || (has_normals && (name == "nx" || name == "ny" || name == "nz")))
      continue;
    if (IsIntegerType(props[k].type)) {
      auto& dst = cloud.int_properties[name];
      dst.resize(vertex_count);
      for (std::size_t i = 0; i < vertex_count; ++i) {
        const double v = values[k][i];
        if (!(v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max()))
          throw Error(where + ": vertex " + std::to_string(i) + ": property '" + name + "' = " + std::to_string(v) +
                      " is outside the int range");
        dst[i] = static_cast<int>(v);
      }
    } else {
      cloud.double_properties[name] = std::move(values[k]);
    }
  }
  return cloud;
}

void WritePolylinesPly(const fs::path& path, const std::vector<std::vector<Eigen::Vector3d>>& polylines) {
  std::size_t nv = 0, ne = 0;
  for (const auto& l : polylines) {
    nv += l.size();
    if (l.size() > 1) ne += l.size() - 1;
  }
  std::ostringstream s;
  s.precision(17);
  s << "ply\nformat ascii 1.0\ncomment polylines written by fvg\nelement vertex " << nv
    << "\nproperty double x\nproperty double y\nproperty double z\nproperty int polyline\nelement edge " << ne
    << "\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  for (std::size_t k = 0; k < polylines.size(); ++k)
    for (const auto& p : polylines[k]) s << p.x() << " " << p.y() << " " << p.z() << " " << k << "\n";
  std::size_t base = 0;
  for (const auto& l : polylines) {
    for (std::size_t i = 1; i < l.size(); ++i) s << base + i - 1 << " " << base + i << "\n";
    base += l.size();
  }
  WriteFileAtomic(path, s.str());
}

}  // namespace fvg
