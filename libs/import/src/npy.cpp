// Strict .npy / .npz reading. The .npy header is a Python dict literal such as
//   {'descr': '<f4', 'fortran_order': False, 'shape': (4, 4), }
// (https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html); we accept exactly
// the three keys, float64/float32 little endian, and data whose length matches the shape.
#include "fvg/import/npy.h"

#include <algorithm>
#include <zip.h>

#include <cstdint>
#include <cstring>
#include <memory>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"

namespace fvg {

namespace {

// Minimal cursor over the header dict with messages that name the array.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& where) : s_(text), where_(where) {}

  void SkipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n')) ++i_;
  }
  bool TryConsume(char c) {
    SkipSpace();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void Expect(char c) {
    if (!TryConsume(c)) Fail(std::string("expected '") + c + "'");
  }
  std::string QuotedString() {
    SkipSpace();
    if (i_ >= s_.size() || (s_[i_] != '\'' && s_[i_] != '"')) Fail("expected a quoted string");
    const char quote = s_[i_++];
    const std::size_t start = i_;
    while (i_ < s_.size() && s_[i_] != quote) ++i_;
    if (i_ >= s_.size()) Fail("unterminated string");
    return std::string(s_.substr(start, i_++ - start));
  }
  bool Boolean() {
    SkipSpace();
    if (s_.substr(i_, 4) == "True") {
      i_ += 4;
      return true;
    }
    if (s_.substr(i_, 5) == "False") {
      i_ += 5;
      return false;
    }
    Fail("expected True or False");
    return false;
  }
  std::vector<std::size_t> Shape() {
    Expect('(');
    std::vector<std::size_t> shape;
    while (!TryConsume(')')) {
      SkipSpace();
      std::size_t value = 0;
      const std::size_t start = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') {
        value = value * 10 + static_cast<std::size_t>(s_[i_] - '0');
        if (value > (std::size_t{1} << 40)) Fail("shape is too large");
        ++i_;
      }
      if (i_ == start) Fail("expected a non-negative integer in shape");
      shape.push_back(value);
      if (!TryConsume(',')) {
        Expect(')');
        break;
      }
    }
    return shape;
  }
  bool AtEnd() {
    SkipSpace();
    return i_ == s_.size();
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(where_ + ": malformed .npy header (" + what + " at column " + std::to_string(i_ + 1) +
                "): " + std::string(s_));
  }

 private:
  std::string_view s_;
  const std::string& where_;
  std::size_t i_ = 0;
};

template <typename T>
T ReadLittleEndian(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));  // the hosts we build for are little endian (static_assert below)
  return value;
}

}  // namespace

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the .npy reader assumes a little-endian host");

NpyArray ParseNpy(std::string_view bytes, const std::string& where) {
  static constexpr char kMagic[] = "\x93NUMPY";
  if (bytes.size() < 10 || bytes.substr(0, 6) != std::string_view(kMagic, 6))
    throw Error(where + ": not a .npy array (bad magic)");
  const int major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw Error(where + ": truncated .npy header");
    header_len = ReadLittleEndian<std::uint32_t>(bytes.data() + 8);
    header_start = 12;
  } else {
    throw Error(where + ": unsupported .npy format version " + std::to_string(major));
  }
  if (header_start + header_len > bytes.size()) throw Error(where + ": truncated .npy header");
  std::string_view header = bytes.substr(header_start, header_len);
  while (!header.empty() && (header.back() == '\n' || header.back() == ' ')) header.remove_suffix(1);

  HeaderParser parser(header, where);
  std::string descr;
  bool fortran_order = false, have_descr = false, have_order = false, have_shape = false;
  std::vector<std::size_t> shape;
  parser.Expect('{');
  while (!parser.TryConsume('}')) {
    const std::string key = parser.QuotedString();
    parser.Expect(':');
    if (key == "descr" && !have_descr) {
      descr = parser.QuotedString();
      have_descr = true;
    } else if (key == "fortran_order" && !have_order) {
      fortran_order = parser.Boolean();
      have_order = true;
    } else if (key == "shape" && !have_shape) {
      shape = parser.Shape();
      have_shape = true;
    } else {
      parser.Fail("unexpected or repeated key '" + key + "'");
    }
    if (!parser.TryConsume(',')) {
      parser.Expect('}');
      break;
    }
  }
  if (!parser.AtEnd()) parser.Fail("trailing characters after the dict");
  if (!have_descr || !have_order || !have_shape)
    throw Error(where + ": .npy header lacks one of 'descr', 'fortran_order', 'shape'");

  std::size_t item_size = 0;
  if (descr == "<f8" || descr == "=f8") item_size = 8;
  else if (descr == "<f4" || descr == "=f4") item_size = 4;
  else
    throw Error(where + ": unsupported .npy dtype '" + descr + "' (expected '<f8' or '<f4')");

  // The element count against the data that follows (the shape alone could overflow).
  const std::size_t data_start = header_start + header_len;
  const std::size_t data_bytes = bytes.size() - data_start;
  std::size_t count = 1, needed = 0;
  for (std::size_t d : shape)
    if (__builtin_mul_overflow(count, d, &count))
      throw Error(where + ": .npy shape overflows (more elements than any file holds)");
  if (__builtin_mul_overflow(count, item_size, &needed))
    throw Error(where + ": .npy shape overflows (more elements than any file holds)");
  if (data_bytes != needed)
    throw Error(where + ": .npy data has " + std::to_string(data_bytes) + " bytes, the shape needs " +
                std::to_string(needed));

  std::vector<double> raw(count);
  const char* p = bytes.data() + data_start;
  for (std::size_t k = 0; k < count; ++k)
    raw[k] = item_size == 8 ? ReadLittleEndian<double>(p + 8 * k)
                            : static_cast<double>(ReadLittleEndian<float>(p + 4 * k));

  NpyArray array;
  array.shape = shape;
  if (!fortran_order || shape.size() < 2) {
    array.data = std::move(raw);
    return array;
  }
  // Fortran order: the first index varies fastest. Convert to C order.
  array.data.resize(count);
  const std::size_t nd = shape.size();
  std::vector<std::size_t> index(nd, 0);
  for (std::size_t k = 0; k < count; ++k) {
    // k is the Fortran offset of `index`; compute its C offset.
    std::size_t c_offset = 0;
    for (std::size_t d = 0; d < nd; ++d) c_offset = c_offset * shape[d] + index[d];
    array.data[c_offset] = raw[k];
    for (std::size_t d = 0; d < nd; ++d) {
      if (++index[d] < shape[d]) break;
      index[d] = 0;
    }
  }
  return array;
}

std::map<std::string, NpyArray> ReadNpz(const std::filesystem::path& path) {
  const std::string name = path.string();
  RequireRegularFile(path);
  int error_code = 0;
  std::unique_ptr<zip_t, decltype(&zip_close)> archive(zip_open(name.c_str(), ZIP_RDONLY, &error_code),
                                                         &zip_close);
  if (!archive) {
    zip_error_t error;
    zip_error_init_with_code(&error, error_code);
    const std::string what = zip_error_strerror(&error);
    zip_error_fini(&error);
    throw Error(name + ": cannot open as .npz (zip): " + what);
  }
  std::map<std::string, NpyArray> arrays;
  double total_bytes = 0;
  const zip_int64_t entries = zip_get_num_entries(archive.get(), 0);
  for (zip_int64_t i = 0; i < entries; ++i) {
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(archive.get(), i, 0, &st) != 0 || !(st.valid & ZIP_STAT_NAME) ||
        !(st.valid & ZIP_STAT_SIZE))
      throw Error(name + ": cannot read zip entry " + std::to_string(i));
    std::string member = st.name;
    const std::string where = name + ": " + member;
    if (member.size() < 4 || member.substr(member.size() - 4) != ".npy")
      throw Error(where + ": member is not a .npy array");
    total_bytes += static_cast<double>(st.size);
    if (!limits::kArrayBytes.Allows(total_bytes)) throw Error(where + ": " + limits::kArrayBytes.Message(total_bytes));
    // A stored member's size is its compressed size; deflate expands at most 1032:1. A declared
    // size beyond that is a corrupt (or hostile) archive: refused before anything is allocated.
    if ((st.valid & ZIP_STAT_COMP_SIZE) && (st.valid & ZIP_STAT_COMP_METHOD)) {
      const double most = st.comp_method == ZIP_CM_STORE ? static_cast<double>(st.comp_size)
                                                         : 1032.0 * static_cast<double>(st.comp_size) + 1024.0;
      if (static_cast<double>(st.size) > most)
        throw Error(where + ": the archive declares " + std::to_string(st.size) + " bytes for a member stored in " +
                    std::to_string(st.comp_size) + " (truncated or corrupt)");
    }
    std::unique_ptr<zip_file_t, decltype(&zip_fclose)> file(zip_fopen_index(archive.get(), i, 0), &zip_fclose);
    if (!file) throw Error(where + ": cannot open member: " + zip_strerror(archive.get()));
    // The size the archive claims is not trusted for allocation (a 2 kB file can claim 750 MB):
    // the member is read in chunks, so memory follows the data actually there, and a member that
    // ends early is an error.
    const std::size_t claimed = static_cast<std::size_t>(st.size);
    std::string bytes;
    bytes.reserve(std::min<std::size_t>(claimed, std::size_t{1} << 20));
    char chunk[1 << 16];
    while (bytes.size() < claimed) {
      const zip_int64_t n =
          zip_fread(file.get(), chunk, static_cast<zip_uint64_t>(std::min<std::size_t>(sizeof chunk, claimed - bytes.size())));
      if (n < 0) throw Error(where + ": cannot read member: " + zip_file_strerror(file.get()));
      if (n == 0)
        throw Error(where + ": member ends after " + std::to_string(bytes.size()) + " of the " + std::to_string(claimed) +
                    " bytes the archive declares (truncated or corrupt)");
      bytes.append(chunk, static_cast<std::size_t>(n));
    }
    const std::string key = member.substr(0, member.size() - 4);
    if (arrays.count(key)) throw Error(where + ": duplicate member");
    arrays.emplace(key, ParseNpy(bytes, where));
  }
  return arrays;
}

}  // namespace fvg
