#!/usr/bin/env bash
# fvg's exact hull against EPVH (Franco-Boyer "Exact Polyhedral Visual Hulls", the public
# implementation https://github.com/avanindra/EPVH), back to back, on the same silhouette
# polygons and cameras: fvg's own PolygonsFromMask (0.5 px, `outside` policy, exported by
# bench/hull_bench), hull time only, one thread. EPVH is never part of fvg: this script builds
# it from a checkout in a scratch folder and skips (exit 0, with a message) when none is there.
#
# Usage: scripts/compare_epvh.sh DATASET_DIR [DATASET_DIR ...]
#   EPVH_SRC=DIR     an EPVH checkout (or its git directory) -- default: a mirror at
#                    /work/.mirror/avanindra+EPVH/repo, else skip. To get one:
#                      git clone https://github.com/avanindra/EPVH /path/to/EPVH
#   SCRATCH=DIR      where EPVH and the harness are built (default /work/scratch/i13/epvh;
#                    never inside the repository)
#   FVG_BUILD=DIR    fvg's build folder (default build/; needs bench/hull_bench)
#   REPEAT=N         runs per tool and dataset (median reported; default 3)
# Prints one line per dataset: polygon edges, fvg and EPVH hull CPU time (median, ms), the
# ratio, both meshes' vertex counts and open or non-manifold edges, and the fraction of EPVH's
# vertices within 0.5 um of one of fvg's. Needs cmake, a C++17 compiler, OpenCV, VTK 9, Eigen
# and nlohmann-json (all in scripts/install-deps.sh through libpcl-dev / libopencv-dev).
#
# How EPVH is driven (the harness written below, our code against EPVH's classes): EPVH takes
# one contour per camera from its own contour extraction (cv::approxPolyDP on top); the harness
# derives from tr::EPVH and runs the steps of EPVH::compute() with every polygon of the view
# (holes included, as an OpenCV-style contour hierarchy) instead, unchanged otherwise. EPVH
# uses no bounding box, so its hull is not cut where fvg's box cuts (the mug's open bottom):
# those vertices differ by design.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
fvg_build="${FVG_BUILD:-$root/build}"
scratch="${SCRATCH:-/work/scratch/i13/epvh}"
repeat="${REPEAT:-3}"
[[ $# -ge 1 ]] || { echo "usage: $0 DATASET_DIR [DATASET_DIR ...]" >&2; exit 2; }
case "$scratch" in "$root"|"$root"/*) echo "compare_epvh: SCRATCH must be outside the repository" >&2; exit 2;; esac

src="${EPVH_SRC:-/work/.mirror/avanindra+EPVH/repo}"
if [[ ! -e "$src" ]]; then
  echo "compare_epvh: skipped: no EPVH checkout at $src (git clone https://github.com/avanindra/EPVH; EPVH_SRC=DIR)"
  exit 0
fi
bench="$fvg_build/bench/hull_bench"
[[ -x "$bench" ]] || { echo "compare_epvh: error: $bench not built (scripts/build.sh)" >&2; exit 1; }

mkdir -p "$scratch"
# EPVH's sources: a checkout, or a bare / mirror git directory (then its HEAD).
if [[ -f "$src/epvh.cpp" ]]; then
  rsync -a --delete --exclude .git "$src"/ "$scratch/EPVH/"
elif git --git-dir="$src" rev-parse HEAD >/dev/null 2>&1; then
  rm -rf "$scratch/EPVH" && mkdir -p "$scratch/EPVH"
  git --git-dir="$src" archive HEAD | tar -x -C "$scratch/EPVH"
else
  echo "compare_epvh: skipped: $src is neither an EPVH checkout nor its git directory"
  exit 0
fi
epvh_commit=$( (git --git-dir="$src" rev-parse --short HEAD || git -C "$src" rev-parse --short HEAD) 2>/dev/null || echo unknown)
# Two one-line guards in the scratch copy (EPVH crashes without them on these polygons):
#  - EPVH::clipEdge reads two strip ids per clipped piece from SegmentClipper::clipSegment2,
#    which can return fewer: read only the pairs that are there;
#  - EPVH::completeVertex dereferences a null generator when estimateMaximalPoint finds no end
#    on the two faces (intersectionIndex outside 0..3): leave that vertex incomplete.
# Both only drop work EPVH could not do; timings and meshes are otherwise EPVH's own.
sed -i 's|int numClippedEdges = clippedEdgesTemp.size();|int numClippedEdges = std::min( ( int )clippedEdgesTemp.size() , ( int )strips.size() / 2 );|' "$scratch/EPVH/epvh.cpp"
sed -i 's/^\(\s*\)int clipCamId = -1;/\1if( !maximalPointGen ) return;\n\1int clipCamId = -1;/' "$scratch/EPVH/epvh.cpp"
if [[ $(grep -c 'strips.size() / 2' "$scratch/EPVH/epvh.cpp") -lt 1 || $(grep -c 'if( !maximalPointGen ) return;' "$scratch/EPVH/epvh.cpp") -lt 2 ]]; then
  echo "compare_epvh: warning: EPVH $epvh_commit differs from the version the guards were written for; running it unguarded" >&2
fi

# The harness (fvg's code): reads fvg's hull input, runs EPVH, reports time and mesh checks.
mkdir -p "$scratch/harness"
cat > "$scratch/harness/epvh_harness.cpp" <<'CPP'
// Drives tr::EPVH on an fvg exact-hull input file (fvg/hull/hull_input.h): every polygon of
// every view, the views' projection matrices; times the hull (CPU, one thread), writes EPVH's
// vertices and counts the open / non-manifold edges of its polygon mesh.
#include <nlohmann/json.hpp>
#include <time.h>
#include <vtkCellArray.h>
#include <vtkIdList.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "camerainfo.h"
#include "epvh.h"

namespace {

double CpuMs() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * t.tv_sec + 1e-6 * t.tv_nsec;
}

struct View {
  Eigen::Matrix<double, 3, 4> P;
  int width = 0, height = 0;
  std::vector<std::vector<Eigen::Vector2d>> polygons;
  std::vector<bool> hole;
};

// EPVH with the polygons given instead of its contour extraction; the remaining steps as in
// EPVH::compute().
class Harness : public tr::EPVH {
 public:
  bool Run(const std::vector<View>& views) {
    const int n = static_cast<int>(views.size());
    mScale.assign(n, 1.0);
    mInvScale.assign(n, 1.0);
    mBoundingBoxImages.resize(n);
    mGeneratorImages.resize(n);
    mOffset.assign(n, cv::Point2f(0, 0));
    mIsOccludingContour.resize(n);
    mObjectContours.resize(n);
    mGenerators.resize(n);
    mStripContourMap.resize(n);
    mContourHierarchies.resize(n);
    buildMostOrthogonalCameras();
    for (int cam = 0; cam < n; ++cam) AddView(cam, views[cam]);
    computeGeneratorNormals();
    buildClippers();
    mCameraViewingEdges.resize(n);
    initiateWithViewingEdges();
    associateViewingEdgesToGenerators();
    initializeVertices();
    bool valid = true;
    for (std::size_t id = 0; id < mVertices.size(); ++id) {
      mVertexChainCounter = 0;
      completeVertex(mVertices[id]);
      if (!mVertices[id]->mLeft || !mVertices[id]->mRight) valid = false;
      if (mVertexChainCounter > 5000) return false;
    }
    return valid;
  }

 private:
  void AddView(int cam, const View& v) {
    std::vector<std::vector<cv::Point2f>> contours;
    for (const auto& poly : v.polygons) {
      std::vector<cv::Point2f> c;
      for (const auto& p : poly) c.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      contours.push_back(c);
    }
    // Hierarchy [next, previous, first child, parent]: a polygon's parent is the smallest
    // polygon containing its first vertex. EPVH's checkSiblings walks index 1, so index 1 is
    // set to the next sibling as well.
    const int m = static_cast<int>(contours.size());
    std::vector<int> parent(m, -1);
    std::vector<double> area(m);
    for (int a = 0; a < m; ++a) area[a] = std::abs(cv::contourArea(contours[a]));
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b)
        if (a != b && area[b] > area[a] && cv::pointPolygonTest(contours[b], contours[a][0], false) > 0 &&
            (parent[a] < 0 || area[b] < area[parent[a]]))
          parent[a] = b;
    std::vector<cv::Vec4i> hierarchy(m, cv::Vec4i(-1, -1, -1, -1));
    std::map<int, std::vector<int>> children;
    for (int a = 0; a < m; ++a) children[parent[a]].push_back(a);
    for (auto& [p, list] : children) {
      for (std::size_t k = 0; k < list.size(); ++k) {
        const int next = k + 1 < list.size() ? list[k + 1] : -1;
        hierarchy[list[k]] = cv::Vec4i(next, next, -1, p);
      }
      if (p >= 0) hierarchy[p][2] = list.front();
    }
    mContourHierarchies[cam] = hierarchy;
    mObjectContours[cam] = contours;
    int strip_id = 0;
    for (int c = 0; c < m; ++c) {
      const int strips = static_cast<int>(contours[c].size());
      std::vector<tr::Generator*> gens(strips);
      for (int s = 0; s < strips; ++s) {
        gens[s] = new tr::Generator();
        gens[s]->leftViewEdgeId = -1;
        gens[s]->rightViewEdgeId = -1;
        gens[s]->stripId = s;
        gens[s]->camId = cam;
        gens[s]->contourId = c;
        gens[s]->normalComputed = false;
      }
      for (int s = 0; s < strips; ++s) {
        gens[s]->mRightGen = gens[(s + 1) % strips];
        gens[s]->mLeftGen = gens[(s - 1 + strips) % strips];
      }
      for (int s = 0; s < strips; ++s) {
        Eigen::Vector3d ray;
        mCalibration->getRay(cam, contours[c][s], ray);
        gens[s]->leftRay = ray;
        gens[(s - 1 + strips) % strips]->rightRay = ray;
      }
      mGenerators[cam].push_back(gens);
      strip_id += strips;
    }
    mStripContourMap[cam].resize(strip_id);
    strip_id = 0;
    for (int c = 0; c < m; ++c)
      for (int s = 0; s < static_cast<int>(contours[c].size()); ++s, ++strip_id) {
        mStripContourMap[cam][strip_id].contourId = c;
        mStripContourMap[cam][strip_id].contourStripId = s;
      }
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: epvh_harness HULL_INPUT.json VERTICES_OUT.txt [keep]\n";
    return 2;
  }
  const bool keep_order = argc > 3 && std::string(argv[3]) == "keep";
  std::ifstream file(argv[1]);
  const nlohmann::json in = nlohmann::json::parse(file);
  std::vector<View> views;
  for (const auto& jv : in.at("views")) {
    View v;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) v.P(r, c) = jv.at("projection").at(r).at(c).get<double>();
    v.width = jv.at("width").get<int>();
    v.height = jv.at("height").get<int>();
    for (const auto& jp : jv.at("polygons")) {
      std::vector<Eigen::Vector2d> poly;
      for (const auto& p : jp.at("points")) poly.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
      // fvg keeps the region on the left (x right, y up); EPVH's contours run the other way
      // (its own alien dataset: negative signed area). "keep" leaves fvg's order, for tests.
      if (!keep_order) std::reverse(poly.begin(), poly.end());
      v.polygons.push_back(poly);
      v.hole.push_back(jp.at("hole").get<bool>());
    }
    views.push_back(v);
  }
  CameraInfo info;
  std::vector<int> cams;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Eigen::Matrix3d M = views[i].P.block<3, 3>(0, 0);
    info.mProjectionMatrices.push_back(views[i].P);
    info.mInvProjectionMatrices.push_back(M.inverse());
    info.mCameraCenters.push_back(-M.inverse() * views[i].P.col(3));
    info.mImageDims.push_back(cv::Size(views[i].width, views[i].height));
    cams.push_back(static_cast<int>(i));
  }
  // Quiet EPVH's progress output on stdout.
  std::streambuf* saved = std::cout.rdbuf();
  std::ostringstream sink;
  std::cout.rdbuf(sink.rdbuf());
  Harness epvh;
  epvh.loadCameraInfo(&info);
  epvh.setSilhouetteCameras(cams);
  const double t0 = CpuMs();
  const bool valid = epvh.Run(views);
  const double t1 = CpuMs();
  vtkSmartPointer<vtkPolyData> mesh = vtkSmartPointer<vtkPolyData>::New();
  epvh.generatePolygons(mesh);
  const double t2 = CpuMs();
  std::cout.rdbuf(saved);
  // Edges used by other than exactly two polygons (points welded by coordinates).
  std::map<std::array<double, 3>, vtkIdType> weld;
  std::vector<vtkIdType> id(mesh->GetNumberOfPoints());
  std::ofstream out(argv[2]);
  out.precision(17);
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p) {
    double x[3];
    mesh->GetPoint(p, x);
    const auto [it, inserted] = weld.emplace(std::array<double, 3>{x[0], x[1], x[2]}, static_cast<vtkIdType>(weld.size()));
    id[p] = it->second;
    if (inserted) out << x[0] << " " << x[1] << " " << x[2] << "\n";
  }
  std::map<std::pair<vtkIdType, vtkIdType>, int> edges;
  vtkSmartPointer<vtkIdList> cell = vtkSmartPointer<vtkIdList>::New();
  std::size_t polygons = 0;
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c) {
    mesh->GetCellPoints(c, cell);
    const vtkIdType k = cell->GetNumberOfIds();
    if (k < 3) continue;
    ++polygons;
    for (vtkIdType e = 0; e < k; ++e) {
      vtkIdType a = id[cell->GetId(e)], b = id[cell->GetId((e + 1) % k)];
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      ++edges[{a, b}];
    }
  }
  std::size_t bad = 0;
  for (const auto& [e, count] : edges) bad += count != 2;
  std::printf("epvh_ms %.1f epvh_polygons_ms %.1f vertices %zu polygons %zu open_or_nonmanifold_edges %zu connections_valid %d\n",
              t1 - t0, t2 - t1, weld.size(), polygons, bad, valid ? 1 : 0);
  return 0;
}
CPP

# EPVH includes the OpenCV 1.x header opencv/cv.h, which OpenCV 4 no longer has.
mkdir -p "$scratch/harness/compat/opencv"
cat > "$scratch/harness/compat/opencv/cv.h" <<'H'
#pragma once
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgproc/imgproc_c.h>
H

cat > "$scratch/harness/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.16)
project(epvh_harness C CXX)  # C: Debian's VTK needs MPI::MPI_C
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d features2d highgui video objdetect)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel CommonTransforms FiltersCore IOGeometry IOPLY IOExport
             RenderingCore RenderingOpenGL2 InteractionStyle RenderingAnnotation)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
set(E ${EPVH_DIR})
file(GLOB epvh_sources ${E}/basevh.cpp ${E}/camerainfo.cpp ${E}/epvh.cpp ${E}/segmentclipper.cpp ${E}/silhouette.cpp
     ${E}/contourio.cpp ${E}/display3droutines.cpp ${E}/math2d.cpp ${E}/math3d.cpp ${E}/sortingpredicates.cpp)
add_library(epvh STATIC ${epvh_sources})
target_include_directories(epvh PUBLIC ${E} ${E}/externalinclues ${CMAKE_CURRENT_SOURCE_DIR}/compat ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(epvh PUBLIC DATASET_DIR="${E}/datasets")
target_compile_options(epvh PRIVATE -w)
target_link_libraries(epvh PUBLIC ${OpenCV_LIBS} ${VTK_LIBRARIES} Eigen3::Eigen)
add_executable(epvh_harness epvh_harness.cpp)
target_link_libraries(epvh_harness PRIVATE epvh nlohmann_json::nlohmann_json)
vtk_module_autoinit(TARGETS epvh_harness MODULES ${VTK_LIBRARIES})
CMAKE

echo "compare_epvh: building EPVH $epvh_commit and the harness in $scratch/harness-build" >&2
cmake -S "$scratch/harness" -B "$scratch/harness-build" -DEPVH_DIR="$scratch/EPVH" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$scratch/harness-build" -j"${FVG_JOBS:-2}" >"$scratch/harness-build.log" 2>&1 ||
  { echo "compare_epvh: error: EPVH / harness build failed, see $scratch/harness-build.log" >&2; exit 1; }
harness="$scratch/harness-build/epvh_harness"

median() { sort -g | awk '{a[NR]=$1} END {if (NR == 0) print "nan"; else if (NR % 2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }

echo "# $(date -u +%FT%TZ) load: $(uptime | sed 's/.*load average: //'); CPU: $(lscpu | sed -n 's/^Model name: *//p'); EPVH $epvh_commit; median of $repeat runs, CPU ms, one thread"
printf "%-22s %7s %12s %12s %8s %10s %10s %10s %10s %12s\n" dataset edges fvg_ms epvh_ms fvg/epvh fvg_verts fvg_open epvh_verts epvh_open epvh_near_fvg
for dataset in "$@"; do
  name=$(basename "$dataset")
  work="$scratch/run/$name"
  mkdir -p "$work"
  # The polygons (exported once; both tools read the same file).
  FVG_BENCH_DATASET="$dataset" FVG_BENCH_OUTSIDE=outside FVG_BENCH_EXPORT="$work/hull_input.json" \
    "$bench" --benchmark_filter=none >/dev/null 2>&1 || true
  [[ -s "$work/hull_input.json" ]] || { echo "compare_epvh: error: no polygons exported for $dataset" >&2; exit 1; }
  fvg_times=() epvh_times=() epvh_line="" fvg_line=""
  for ((r = 0; r < repeat; ++r)); do
    fvg_line=$(FVG_BENCH_HULL_INPUT="$work/hull_input.json" FVG_BENCH_WRITE_MESH="$work/fvg.ply" "$bench" \
      --benchmark_filter='BM_ExactHullViewingEdges/threads:1$' --benchmark_min_time=0 --benchmark_format=json 2>/dev/null)
    fvg_times+=("$(echo "$fvg_line" | python3 -c 'import json,sys; b=json.load(sys.stdin)["benchmarks"][0]; print(b["cpu_time"])')")
    if epvh_line=$("$harness" "$work/hull_input.json" "$work/epvh_vertices.txt" 2>"$work/epvh_stderr.txt"); then
      epvh_times+=("$(echo "$epvh_line" | sed 's/.*epvh_ms \([0-9.]*\).*/\1/')")
    else
      epvh_line="crashed (exit $?, $work/epvh_stderr.txt)"
      break
    fi
  done
  fvg_ms=$(printf "%s\n" "${fvg_times[@]}" | median)
  stats=$(echo "$fvg_line" | python3 -c '
import json, sys
b = json.load(sys.stdin)["benchmarks"][0]
print(int(b["polygon_edges"]), int(b["vertices"]), int(b["open_edges"]))')
  read -r edges fvg_verts fvg_open <<<"$stats"
  if [[ ${#epvh_times[@]} -gt 0 ]]; then
    epvh_ms=$(printf "%s\n" "${epvh_times[@]}" | median)
    epvh_verts=$(echo "$epvh_line" | sed 's/.*vertices \([0-9]*\).*/\1/')
    epvh_open=$(echo "$epvh_line" | sed 's/.*open_or_nonmanifold_edges \([0-9]*\).*/\1/')
    near=$(python3 - "$work/fvg.ply" "$work/epvh_vertices.txt" <<'PY'
import struct, sys
def ply_vertices(path):
    data = open(path, 'rb').read()
    end = data.index(b'end_header\n') + len(b'end_header\n')
    header = data[:end].decode().split('\n')
    n = int([l for l in header if l.startswith('element vertex')][0].split()[-1])
    return [struct.unpack_from('<3d', data, end + 24 * i) for i in range(n)]
fvg = ply_vertices(sys.argv[1])
epvh = [tuple(map(float, l.split())) for l in open(sys.argv[2]) if l.strip()]
tol, cell = 0.5e-6, 1e-6
grid = {}
for p in fvg:
    grid.setdefault(tuple(int(c // cell) for c in p), []).append(p)
def near(p):
    k = tuple(int(c // cell) for c in p)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                for q in grid.get((k[0] + dx, k[1] + dy, k[2] + dz), ()):
                    if sum((a - b) ** 2 for a, b in zip(p, q)) <= tol * tol:
                        return True
    return False
print("%.4f" % (sum(near(p) for p in epvh) / max(len(epvh), 1)))
PY
)
    ratio=$(python3 -c "print('%.3f' % ($fvg_ms / $epvh_ms))")
  else
    epvh_ms="$epvh_line" epvh_verts=- epvh_open=- near=- ratio=-
  fi
  printf "%-22s %7s %12.1f %12s %8s %10s %10s %10s %10s %12s\n" "$name" "$edges" "$fvg_ms" "$epvh_ms" "$ratio" "$fvg_verts" \
    "$fvg_open" "$epvh_verts" "$epvh_open" "$near"
done
