// Mesh IO through CGAL's polygon-soup readers/writers (PLY, OBJ, OFF, STL); point clouds through
// a small vertex-only PLY reader/writer of our own, because CGAL's Point_set_3 reader needs every
// property's C++ type known in advance and our clouds carry arbitrary named properties.
#include "fvg/io/mesh_io.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"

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
}  // namespace

TriangleMesh ReadMesh(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": mesh file not found");
  const std::string ext = LowerExtension(path);
  if (!IsMeshExtension(ext)) throw Error(path.string() + ": unknown mesh format (expected .ply, .obj, .off or .stl)");
  std::vector<CgalKernel::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  try {
    ok = CGAL::IO::read_polygon_soup(path.string(), points, polygons, CGAL::parameters::verbose(false));
  } catch (const std::exception& e) {
    throw Error(path.string() + ": cannot read mesh: " + e.what());
  }
  if (!ok) throw Error(path.string() + ": cannot read mesh (malformed " + ext + " file)");
  if (polygons.empty()) throw Error(path.string() + ": mesh has no faces");
  TriangleMesh mesh;
  mesh.vertices.reserve(points.size());
  for (const auto& p : points) {
    const Eigen::Vector3d v(p.x(), p.y(), p.z());
    if (!v.allFinite()) throw Error(path.string() + ": mesh has a non-finite vertex coordinate");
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

int TypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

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
      if (count < 0) throw Error(here + ": malformed element line");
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
      if (TypeSize(p.type) == 0 || p.name.empty()) throw Error(here + ": malformed property line");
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

  std::vector<std::vector<double>> values(props.size(), std::vector<double>(vertex_count));
  if (format == "ascii") {
    for (std::size_t i = 0; i < vertex_count; ++i) {
      if (!next_line(&line)) throw Error(where + ": file ends after " + std::to_string(i) + " of " + std::to_string(vertex_count) + " vertices");
      std::istringstream s(line);
      for (std::size_t k = 0; k < props.size(); ++k)
        if (!(s >> values[k][i])) throw Error(where + ":" + std::to_string(line_no) + ": malformed vertex line");
    }
  } else {
    std::size_t record = 0;
    for (const auto& p : props) record += TypeSize(p.type);
    if (text.size() - pos < record * vertex_count)
      throw Error(where + ": file is truncated (binary vertex data shorter than the header says)");
    const char* data = text.data() + pos;
    for (std::size_t i = 0; i < vertex_count; ++i)
      for (std::size_t k = 0; k < props.size(); ++k) {
        values[k][i] = ReadBinaryValue(data, props[k].type);
        data += TypeSize(props[k].type);
      }
  }
  PointCloud cloud;
  cloud.points.resize(vertex_count);
  if (has_normals) cloud.normals.resize(vertex_count);
  for (std::size_t i = 0; i < vertex_count; ++i) {
    cloud.points[i] = {values[index["x"]][i], values[index["y"]][i], values[index["z"]][i]};
    if (!cloud.points[i].allFinite()) throw Error(where + ": vertex " + std::to_string(i) + " is not finite");
    if (has_normals) cloud.normals[i] = {values[index["nx"]][i], values[index["ny"]][i], values[index["nz"]][i]};
  }
  for (std::size_t k = 0; k < props.size(); ++k) {
    const std::string& name = props[k].name;
    if (name == "x" || name == "y" || name == "z" || (has_normals && (name == "nx" || name == "ny" || name == "nz")))
      continue;
    if (IsIntegerType(props[k].type)) {
      auto& dst = cloud.int_properties[name];
      dst.resize(vertex_count);
      for (std::size_t i = 0; i < vertex_count; ++i) dst[i] = static_cast<int>(values[k][i]);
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
