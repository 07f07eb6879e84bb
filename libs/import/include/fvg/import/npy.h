#pragma once
// A small, strict reader for numpy .npy arrays of float64/float32 (little endian) and for .npz
// archives (zip files of .npy, read with libzip). Anything else (other dtypes, big endian,
// truncated data, an unparsable header) is an fvg::Error naming the file and the array.
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace fvg {

struct NpyArray {
  std::vector<std::size_t> shape;  // () for a scalar
  std::vector<double> data;        // row-major (C order), converted to double

  std::size_t size() const { return data.size(); }
  // Element (r, c) of a 2-D array.
  double at(std::size_t r, std::size_t c) const { return data.at(r * shape.at(1) + c); }
};

// Parses the bytes of one .npy file; `where` names it in messages ("x.npz: world_mat_0.npy").
// Accepts format versions 1.0, 2.0 and 3.0, descr '<f8' / '<f4' (also '=' on this little-endian
// host), fortran_order True or False (converted to C order).
NpyArray ParseNpy(std::string_view bytes, const std::string& where);

// Reads every member of an .npz archive; keys are the member names without ".npy".
std::map<std::string, NpyArray> ReadNpz(const std::filesystem::path& path);

}  // namespace fvg
