// The strict .npy/.npz reader against hand-built files (layout per the numpy format spec).
#include <gtest/gtest.h>
#include <zip.h>

#include <cstring>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/import/npy.h"
#include "fvg_test.h"

namespace fvg {
namespace {

// A version-1.0 .npy file: magic, header padded with spaces to a multiple of 64 bytes, data.
template <typename T>
std::string MakeNpy(const std::string& dict, const std::vector<T>& values) {
  std::string header = dict;
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  const std::size_t start = bytes.size();
  bytes.resize(start + values.size() * sizeof(T));
  std::memcpy(bytes.data() + start, values.data(), values.size() * sizeof(T));
  return bytes;
}

TEST(Npy, ReadsFloat64AndFloat32InCOrder) {
  const NpyArray a = ParseNpy(MakeNpy<double>("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }",
                                              {1, 2, 3, 4, 5, 6.5}), "a");
  ASSERT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(a.at(0, 2), 3);
  EXPECT_EQ(a.at(1, 2), 6.5);
  const NpyArray b = ParseNpy(MakeNpy<float>("{'descr': '<f4', 'fortran_order': False, 'shape': (4,), }",
                                             {0.25f, -1.5f, 3e8f, 7}), "b");
  ASSERT_EQ(b.shape, (std::vector<std::size_t>{4}));
  EXPECT_EQ(b.data[1], -1.5);
  EXPECT_EQ(b.data[2], static_cast<double>(3e8f));
  const NpyArray s = ParseNpy(MakeNpy<double>("{'descr': '<f8', 'fortran_order': False, 'shape': (), }", {42}), "s");
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.data, std::vector<double>{42});
}

TEST(Npy, ConvertsFortranOrder) {
  // Fortran order stores columns first: [[1, 2, 3], [4, 5, 6]] is 1 4 2 5 3 6.
  const NpyArray a = ParseNpy(MakeNpy<double>("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }",
                                              {1, 4, 2, 5, 3, 6}), "f");
  EXPECT_EQ(a.data, (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

TEST(Npy, RejectsWhatItDoesNotUnderstand) {
  const auto message = [](const std::string& bytes) {
    try {
      ParseNpy(bytes, "x.npz: m.npy");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(MakeNpy<double>("{'descr': '>f8', 'fortran_order': False, 'shape': (1,), }", {1})).find("unsupported .npy dtype '>f8'"), std::string::npos);
  EXPECT_NE(message(MakeNpy<double>("{'descr': '<i8', 'fortran_order': False, 'shape': (1,), }", {1})).find("dtype"), std::string::npos);
  EXPECT_NE(message(MakeNpy<double>("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }", {1, 2, 3})).find("bytes, the shape needs 32"), std::string::npos);
  EXPECT_NE(message(MakeNpy<double>("{'descr': '<f8', 'shape': (1,), }", {1})).find("lacks"), std::string::npos);
  EXPECT_NE(message(MakeNpy<double>("{'descr': '<f8', 'fortran_order': Maybe, 'shape': (1,), }", {1})).find("True or False"), std::string::npos);
  EXPECT_NE(message(std::string("\x93NUMPX\x01\x00\x00\x00", 10)).find("bad magic"), std::string::npos);
  EXPECT_EQ(message(MakeNpy<double>("{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }", {1})), "");
  // A header length beyond the file.
  EXPECT_NE(message(std::string("\x93NUMPY\x01\x00\x40\x00{}", 12)).find("x.npz: m.npy: truncated .npy header"), std::string::npos);
}

TEST(Npz, ReadsAZipOfArrays) {
  fvg::testing::TempDir tmp;
  const std::string path = (tmp.path() / "cams.npz").string();
  const std::string a = MakeNpy<double>("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }", {1, 2, 3, 4});
  const std::string b = MakeNpy<float>("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", {9});
  int err = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  ASSERT_NE(archive, nullptr);
  for (const auto& [name, bytes] : {std::pair{"world_mat_0.npy", &a}, std::pair{"scale.npy", &b}}) {
    zip_source_t* source = zip_source_buffer(archive, bytes->data(), bytes->size(), 0);
    ASSERT_GE(zip_file_add(archive, name, source, ZIP_FL_OVERWRITE), 0);
  }
  ASSERT_EQ(zip_close(archive), 0);
  const auto arrays = ReadNpz(path);
  ASSERT_EQ(arrays.size(), 2u);
  EXPECT_EQ(arrays.at("world_mat_0").at(1, 0), 3);
  EXPECT_EQ(arrays.at("scale").data, std::vector<double>{9});
  EXPECT_THROW(ReadNpz(tmp.path() / "missing.npz"), Error);
}

// A member whose declared size is far beyond its data (a 2 kB file that claimed 750 MB took 15 s
// and 785 MB to reject, found by fuzzing): memory follows the data, and the error says so.
TEST(Npz, AMemberThatClaimsMoreThanItHoldsIsRejectedWithoutAllocatingIt) {
  fvg::testing::TempDir tmp;
  const std::string path = (tmp.path() / "claims.npz").string();
  const std::string a = MakeNpy<double>("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }", {1, 2, 3, 4});
  int err = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  ASSERT_NE(archive, nullptr);
  zip_source_t* source = zip_source_buffer(archive, a.data(), a.size(), 0);
  const zip_int64_t index = zip_file_add(archive, "world_mat_0.npy", source, ZIP_FL_OVERWRITE);
  ASSERT_GE(index, 0);
  ASSERT_EQ(zip_set_file_compression(archive, static_cast<zip_uint64_t>(index), ZIP_CM_STORE, 0), 0);
  ASSERT_EQ(zip_close(archive), 0);
  // Patch the uncompressed size in the local header (offset 22) and the central directory entry
  // (offset 24) to 750 000 000 bytes.
  std::string bytes = fvg::ReadFile(path);
  const std::uint32_t claimed = 750000000u;
  ASSERT_EQ(bytes.compare(0, 4, "PK\x03\x04"), 0);
  std::memcpy(bytes.data() + 22, &claimed, 4);
  const std::size_t central = bytes.find("PK\x01\x02");
  ASSERT_NE(central, std::string::npos);
  std::memcpy(bytes.data() + central + 24, &claimed, 4);
  fvg::WriteFileAtomic(path, bytes);
  try {
    ReadNpz(path);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("world_mat_0.npy: the archive declares 750000000 bytes for a member stored in " +
                        std::to_string(a.size())),
              std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace fvg
