#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/io/mesh_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {
namespace fs = std::filesystem;

// Unit cube [0,1]^3 with outward counter-clockwise triangles: volume 1, area 6.
TriangleMesh UnitCube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({q[0], q[1], q[2]});
    m.faces.push_back({q[0], q[2], q[3]});
  }
  return m;
}

TEST(MeshIo, CubeMeasures) {
  const TriangleMesh cube = UnitCube();
  EXPECT_NEAR(cube.SignedVolume(), 1.0, 1e-15);
  EXPECT_NEAR(cube.SurfaceArea(), 6.0, 1e-15);
  EXPECT_TRUE(cube.IsClosed());
  TriangleMesh open = cube;
  open.faces.pop_back();
  EXPECT_FALSE(open.IsClosed());
  EXPECT_EQ(open.CountNonManifoldOrBoundaryEdges(), 3u);
}

TEST(MeshIo, RoundTripEveryFormat) {
  testing::TempDir tmp;
  const TriangleMesh cube = UnitCube();
  for (const char* ext : {".ply", ".obj", ".off", ".stl"}) {
    const auto path = tmp.path() / (std::string("cube") + ext);
    WriteMesh(path, cube);
    const TriangleMesh back = ReadMesh(path);
    EXPECT_EQ(back.faces.size(), 12u) << ext;
    EXPECT_NEAR(back.SignedVolume(), 1.0, 1e-6) << ext;
    if (std::string(ext) != ".stl") {  // STL stores triangle soup: vertices are re-merged or not
      EXPECT_EQ(back.vertices.size(), 8u) << ext;
      EXPECT_TRUE(back.IsClosed()) << ext;
    }
  }
}

TEST(MeshIo, ReadsQuadsAndRejectsBadFiles) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "quad.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const TriangleMesh quad = ReadMesh(tmp.path() / "quad.off");
  EXPECT_EQ(quad.faces.size(), 2u);
  EXPECT_NEAR(quad.SurfaceArea(), 1.0, 1e-15);
  WriteFileAtomic(tmp.path() / "bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
  EXPECT_THROW(ReadMesh(tmp.path() / "bad.off"), Error);
  EXPECT_THROW(ReadMesh(tmp.path() / "none.obj"), Error);
  WriteFileAtomic(tmp.path() / "x.xyz", "0 0 0\n");
  EXPECT_THROW(ReadMesh(tmp.path() / "x.xyz"), Error);
}

TEST(MeshIo, ReadsYcbMug) {
  FVG_REQUIRE_SHARED("meshes/ycb/025_mug/mug_visual.obj");
  const TriangleMesh mug = ReadMesh(testing::SharedDatasets() / "meshes/ycb/025_mug/mug_visual.obj");
  EXPECT_GT(mug.vertices.size(), 8000u);
  EXPECT_GT(mug.faces.size(), 15000u);
  // The dataset README: re-centred, bottom at z = 0, metres (a mug is ~10 cm tall).
  EXPECT_NEAR(mug.BoundingMin().z(), 0.0, 1e-3);
  EXPECT_GT(mug.BoundingMax().z(), 0.05);
  EXPECT_LT(mug.BoundingMax().z(), 0.2);
}

TEST(PointCloudPly, BinaryRoundTripWithProperties) {
  testing::TempDir tmp;
  PointCloud cloud;
  for (int i = 0; i < 5; ++i) {
    cloud.points.emplace_back(i, 2.0 * i, -0.5 * i);
    cloud.normals.push_back(Eigen::Vector3d(1, i, 0).normalized());
    cloud.int_properties["grid_index"].push_back(100 + i);
    cloud.double_properties["confidence"].push_back(0.1 * i);
  }
  WritePointCloudPly(tmp.path() / "c.ply", cloud);
  const PointCloud back = ReadPointCloudPly(tmp.path() / "c.ply");
  ASSERT_EQ(back.size(), 5u);
  ASSERT_TRUE(back.HasNormals());
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(back.points[i], cloud.points[i]);
    EXPECT_EQ(back.normals[i], cloud.normals[i]);
    EXPECT_EQ(back.int_properties.at("grid_index")[i], 100 + i);
    EXPECT_EQ(back.double_properties.at("confidence")[i], 0.1 * i);
  }
}

TEST(PointCloudPly, ReadsAsciiWithFacesAndReportsTruncation) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "a.ply",
                  "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                  "property float z\nproperty uchar state\nelement face 0\nproperty list uchar int vertex_indices\n"
                  "end_header\n1 2 3 2\n4 5 6 3\n");
  const PointCloud a = ReadPointCloudPly(tmp.path() / "a.ply");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.points[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(a.int_properties.at("state")[1], 3);
  EXPECT_FALSE(a.HasNormals());
  WriteFileAtomic(tmp.path() / "t.ply",
                  "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty double x\n"
                  "property double y\nproperty double z\nend_header\nabc");
  EXPECT_THROW(ReadPointCloudPly(tmp.path() / "t.ply"), Error);
}

// What `read` throws, or "" when it does not.
template <typename Read>
std::string ErrorOf(Read&& read) {
  try {
    read();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(MeshIo, OffVariantsReadTheirGeometryAndMalformedOnesNameTheLine) {
  testing::TempDir tmp;
  // A COFF quad with RGBA vertex colours and a face colour, comments and blank lines: the unit
  // square in z = 0, two triangles of area 1/2 each.
  WriteFileAtomic(tmp.path() / "colour.off",
                  "COFF # coloured\n\n4 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n# a comment line\n"
                  "1 1 0 0 0 255 255\n0 1 0 9 9 9 255\n4 0 1 2 3 200 10 10\n");
  const TriangleMesh colour = ReadMesh(tmp.path() / "colour.off");
  ASSERT_EQ(colour.vertices.size(), 4u);
  EXPECT_EQ(colour.vertices[2], Eigen::Vector3d(1, 1, 0));
  ASSERT_EQ(colour.faces.size(), 2u);
  EXPECT_NEAR(colour.SurfaceArea(), 1.0, 1e-15);
  // NOFF (a normal after each vertex) and the counts on the keyword's line.
  WriteFileAtomic(tmp.path() / "normals.off",
                  "NOFF 3 1 0\n0 0 0 0 0 1\n2 0 0 0 0 1\n0 2 0 0 0 1\n3 0 1 2\n");
  EXPECT_NEAR(ReadMesh(tmp.path() / "normals.off").SurfaceArea(), 2.0, 1e-15);
  WriteFileAtomic(tmp.path() / "index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  EXPECT_NE(ErrorOf([&] { ReadMesh(tmp.path() / "index.off"); }).find("index.off:6: face 0: vertex index 2"),
            std::string::npos);
  WriteFileAtomic(tmp.path() / "binary.off", "OFF BINARY\n");
  EXPECT_NE(ErrorOf([&] { ReadMesh(tmp.path() / "binary.off"); }).find("binary OFF is not supported"),
            std::string::npos);
  WriteFileAtomic(tmp.path() / "short.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(ErrorOf([&] { ReadMesh(tmp.path() / "short.off"); }).find("short.off:4: vertex 1: expected three"),
            std::string::npos);
}

// CGAL's PLY reader trusts the header; fvg validates it first (each case crashed CGAL's reader).
TEST(MeshIo, PlyHeadersAreValidatedBeforeTheyAreRead) {
  testing::TempDir tmp;
  const std::string vertex = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  auto error_of = [&](const std::string& name, const std::string& text) {
    WriteFileAtomic(tmp.path() / name, text);
    return ErrorOf([&] { ReadMesh(tmp.path() / name); });
  };
  // The well-formed file reads (the control).
  WriteFileAtomic(tmp.path() / "ok.ply", "ply\nformat ascii 1.0\ncomment c\n" + vertex + face + body);
  EXPECT_NEAR(ReadMesh(tmp.path() / "ok.ply").SurfaceArea(), 0.5, 1e-7);
  EXPECT_NE(error_of("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\n" + vertex + face + body)
                .find("orphan.ply:3: PLY property line before any element"),
            std::string::npos);
  EXPECT_NE(error_of("type.ply", "ply\nformat ascii 1.0\n" + vertex + "property quad w\n" + face + body)
                .find("type.ply:7: malformed PLY property line"),
            std::string::npos);
  EXPECT_NE(error_of("noz.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n" +
                                    face + body)
                .find("the PLY vertex element has no scalar property 'z'"),
            std::string::npos);
  EXPECT_NE(error_of("intz.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                     "property int32 z\n" + face + body)
                .find("the PLY vertex property 'z' is int32 (expected float or double)"),
            std::string::npos);
  EXPECT_NE(error_of("count.ply", "ply\nformat ascii 1.0\n" + vertex +
                                      "element face 1\nproperty list int int vertex_indices\nend_header\n" + body)
                .find("count.ply:8: PLY list count type int is not supported"),
            std::string::npos);
  EXPECT_NE(error_of("noformat.ply", "ply\n" + vertex + face + body).find("format line must come before"),
            std::string::npos);
  EXPECT_NE(error_of("junk.ply", "ply\nformat ascii 1.0\nelemnt vertex 3\n" + vertex + face + body)
                .find("junk.ply:3: unknown PLY header line 'elemnt vertex 3'"),
            std::string::npos);
  EXPECT_NE(error_of("noend.ply", "ply\nformat ascii 1.0\n" + vertex).find("no end_header"), std::string::npos);
}

TEST(MeshIo, HeaderCountsAreCheckedAgainstTheFileSize) {
  testing::TempDir tmp;
  const fs::path ply = tmp.path() / "claims.ply";
  WriteFileAtomic(ply,
                  "ply\nformat ascii 1.0\nelement vertex 200000000\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n");
  EXPECT_NE(ErrorOf([&] { ReadMesh(ply); }).find("claims.ply: header declares"), std::string::npos);
  const fs::path binary = tmp.path() / "binary.ply";
  WriteFileAtomic(binary,
                  "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty double x\nproperty double y\n"
                  "property double z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n" +
                      std::string(1000 * 24 - 1, '\0'));  // one byte short
  EXPECT_NE(ErrorOf([&] { ReadMesh(binary); }).find("header declares"), std::string::npos);
  const fs::path off = tmp.path() / "claims.off";
  WriteFileAtomic(off, "OFF\n100000000 1 0\n0 0 0\n");
  EXPECT_NE(ErrorOf([&] { ReadMesh(off); }).find("claims.off: header declares 100000001 vertices and faces"),
            std::string::npos);
  // Binary STL: 80-byte header, the triangle count, 50 bytes per triangle.
  std::string stl(84, '\0');
  const std::uint32_t triangles = 4000000000u;
  std::memcpy(stl.data() + 80, &triangles, 4);
  WriteFileAtomic(tmp.path() / "claims.stl", stl);
  EXPECT_NE(ErrorOf([&] { ReadMesh(tmp.path() / "claims.stl"); }).find("header declares 4000000000 triangles"),
            std::string::npos);
  // A consistent file still reads.
  WriteFileAtomic(tmp.path() / "tri.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2");
  EXPECT_EQ(ReadMesh(tmp.path() / "tri.off").faces.size(), 1u);
}

TEST(MeshIo, CoordinatesBeyondTheSafeRangeAreRefused) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "far.off", "OFF\n3 1 0\n0 0 0\n1e300 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(ErrorOf([&] { ReadMesh(tmp.path() / "far.off"); }).find("far.off: mesh has a vertex coordinate beyond"),
            std::string::npos);
  PointCloud cloud;
  cloud.points = {{0, 0, 0}, {0, 0, 1e39}};
  WritePointCloudPly(tmp.path() / "far.ply", cloud);
  EXPECT_NE(ErrorOf([&] { ReadPointCloudPly(tmp.path() / "far.ply"); }).find("vertex 1 has a coordinate beyond"),
            std::string::npos);
}

TEST(PointCloudPly, HeaderCountsAndValueRangesAreChecked) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "huge.ply",
                  "ply\nformat ascii 1.0\nelement vertex 200000000\nproperty float x\nproperty float y\n"
                  "property float z\nend_header\n0 0 0\n");
  EXPECT_NE(ErrorOf([&] { ReadPointCloudPly(tmp.path() / "huge.ply"); })
                .find("huge.ply: header declares 200000000 vertices, but the file has only"),
            std::string::npos);
  WriteFileAtomic(tmp.path() / "overflow.ply",
                  "ply\nformat ascii 1.0\nelement vertex 99999999999999999999\nproperty float x\nend_header\n");
  EXPECT_NE(ErrorOf([&] { ReadPointCloudPly(tmp.path() / "overflow.ply"); }).find("malformed element line"),
            std::string::npos);
  WriteFileAtomic(tmp.path() / "int.ply",
                  "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                  "property int grid_index\nend_header\n0 0 0 1e30");
  EXPECT_NE(ErrorOf([&] { ReadPointCloudPly(tmp.path() / "int.ply"); }).find("outside the int range"),
            std::string::npos);
  // One vertex without a final newline is whole.
  WriteFileAtomic(tmp.path() / "one.ply",
                  "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                  "end_header\n1 2 3");
  EXPECT_EQ(ReadPointCloudPly(tmp.path() / "one.ply").points.at(0), Eigen::Vector3d(1, 2, 3));
}

TEST(PolylinesPly, WritesVerticesAndEdges) {
  testing::TempDir tmp;
  WritePolylinesPly(tmp.path() / "p.ply", {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{0, 0, 1}, {0, 0, 2}}});
  const PointCloud back = ReadPointCloudPly(tmp.path() / "p.ply");
  ASSERT_EQ(back.size(), 5u);
  EXPECT_EQ(back.int_properties.at("polyline")[4], 1);
  const std::string text = ReadFile(tmp.path() / "p.ply");
  EXPECT_NE(text.find("element edge 3"), std::string::npos);
}

}  // namespace
}  // namespace fvg
