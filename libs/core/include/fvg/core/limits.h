#pragma once
// Bounds on what one input file or one option value may ask for, checked before the allocation
// or the work it would cause (a 117-byte PLY header must not allocate gigabytes, an option must
// not start a computation that cannot finish). Every limit can be raised with its environment
// variable, which the error message names. docs/robustness.md lists them.
#include <cstddef>
#include <string>

namespace fvg {

struct Limit {
  const char* env;      // environment variable that overrides the default, e.g. FVG_MAX_IMAGE_PIXELS
  const char* what;     // what is counted, e.g. "pixels in one image"
  double default_value;

  // The default, or the environment variable's value (a positive number; else fvg::Error).
  double Value() const;
  // "<value> <what> is above the limit of <Value()> (set <env> to raise it)".
  std::string Message(double value) const;
  bool Allows(double value) const { return value <= Value(); }
};

namespace limits {
// One decoded image: width x height (2^28: 16384 x 16384).
inline constexpr Limit kImagePixels{"FVG_MAX_IMAGE_PIXELS", "pixels in one image", 268435456.0};
// One JSON file (dataset.json, hand, NeRF transforms): its parsed form takes ~10x the text.
inline constexpr Limit kJsonBytes{"FVG_MAX_JSON_BYTES", "bytes in one JSON file", 268435456.0};
// One text or binary input read whole (camera files, point-cloud PLY, npz members).
inline constexpr Limit kFileBytes{"FVG_MAX_INPUT_BYTES", "bytes in one input file", 4294967296.0};
// Decompressed arrays of one .npz archive.
inline constexpr Limit kArrayBytes{"FVG_MAX_ARRAY_BYTES", "bytes of arrays in one .npz", 1073741824.0};
// Views of one dataset or import.
inline constexpr Limit kViews{"FVG_MAX_VIEWS", "views", 100000.0};
// Vertices (points) and faces of one mesh or point cloud read from a file.
inline constexpr Limit kMeshVertices{"FVG_MAX_MESH_VERTICES", "vertices", 5.0e7};
inline constexpr Limit kMeshFaces{"FVG_MAX_MESH_FACES", "faces", 1.0e8};
// Sphere points of one reconstruction (--ns): ~100 bytes each while compressing.
inline constexpr Limit kSpherePoints{"FVG_MAX_SPHERE_POINTS", "sphere points", 2.0e7};
// Worker threads of one pool (--threads).
inline constexpr Limit kThreads{"FVG_MAX_THREADS", "threads", 4096.0};
// Candidate combinations the local planner enumerates per move (9 per finger: 9^fingers).
inline constexpr Limit kGraspCombinations{"FVG_MAX_GRASP_COMBINATIONS", "candidate combinations per planner move",
                                          1.0e6};
// Compression snapshots fvg-plan replays (--replay-steps): the planner runs on each.
inline constexpr Limit kReplaySteps{"FVG_MAX_REPLAY_STEPS", "replay steps", 10000.0};
// Points over all replayed snapshots of fvg-plan (--replay-steps x surface points).
inline constexpr Limit kSnapshotPoints{"FVG_MAX_SNAPSHOT_POINTS", "snapshot points (replay steps x surface points)",
                                       1.0e8};
// Random samples of one accuracy measure (fvg-eval --samples, --iou-samples).
inline constexpr Limit kSamples{"FVG_MAX_SAMPLES", "samples", 1.0e8};
// Files an output transaction carries over from an existing --out folder.
inline constexpr Limit kCarriedFiles{"FVG_MAX_CARRIED_FILES", "files kept from the existing output folder", 1.0e6};
}  // namespace limits

// Largest |coordinate| accepted from files and options (metres). Far beyond any object or scene,
// and small enough that squared distances stay finite in float (PCL's kd-tree) and that the
// filtered exact predicates of CGAL never see an overflowed intermediate (which ends in SIGFPE
// inside GMP).
inline constexpr double kMaxCoordinate = 1.0e9;

}  // namespace fvg
