#include "hinflow/io/matfile.hpp"

#include <matio.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/version.hpp"

namespace hinflow::io {

MatWriter::MatWriter(const std::string& path) : path_(path), tmp_(temporary_name(path)) {
  mat_ = Mat_CreateVer(tmp_.c_str(), nullptr, MAT_FT_MAT5);
  if (!mat_) throw InputError("cannot create output file '" + path + "'");
}

MatWriter::~MatWriter() {
  if (mat_) Mat_Close(static_cast<mat_t*>(mat_));
  if (!committed_) std::remove(tmp_.c_str());
}

void MatWriter::write(const std::string& name, const Eigen::MatrixXd& m) {
  size_t dims[2] = {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())};
  Eigen::MatrixXd colmajor = m;  // Eigen default is column-major, as MATLAB
  matvar_t* v = Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, colmajor.data(), 0);
  if (!v || Mat_VarWrite(static_cast<mat_t*>(mat_), v, MAT_COMPRESSION_NONE) != 0)
    throw std::runtime_error("matio: cannot write variable " + name);
  Mat_VarFree(v);
}

void MatWriter::write(const std::string& name, double value) {
  Eigen::MatrixXd m(1, 1);
  m(0, 0) = value;
  write(name, m);
}

void MatWriter::write(const std::string& name, const std::string& text) {
  size_t dims[2] = {1, text.size()};
  std::string copy = text;
  matvar_t* v = Mat_VarCreate(name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, dims, copy.data(), 0);
  if (!v || Mat_VarWrite(static_cast<mat_t*>(mat_), v, MAT_COMPRESSION_NONE) != 0)
    throw std::runtime_error("matio: cannot write variable " + name);
  Mat_VarFree(v);
}

void MatWriter::provenance(const std::string& resolved_toml) {
  write("hinflow_version", version());
  write("git_revision", git_revision());
  write("configuration", resolved_toml);
}

void MatWriter::commit() {
  if (committed_) return;
  Mat_Close(static_cast<mat_t*>(mat_));
  mat_ = nullptr;
  commit_temporary(tmp_, path_);
  committed_ = true;
}

namespace {

// Structural check of a MAT file before matio sees it. matio allocates what the headers claim
// (a name of 2^31 bytes, a 10^9 x 10^9 matrix in a 200-byte file) and cannot be told not to; this
// walks the element tags of MAT 5 files (inflating compressed variables, with a cap), checks
// that every element lies inside its parent and that every array holds at least as many bytes
// as its dimensions need, and does the same for the per-variable headers of MAT 4 files.
// MAT 7.3 files are HDF5 files and left to the HDF5 library.
class MatScan {
 public:
  MatScan(const std::string& path, std::string bytes) : path_(path), b_(std::move(bytes)) {}

  void run() {
    if (b_.size() >= 128 && (b_.compare(126, 2, "IM") == 0 || b_.compare(126, 2, "MI") == 0)) {
      swap_ = b_.compare(126, 2, "MI") == 0;  // the file's byte order differs from ours (little endian)
      const unsigned version = u16(124);
      if (version == 0x0200) return;  // MAT 7.3: HDF5
      if (version != 0x0100) bad("unknown MAT 5 version " + std::to_string(version));
      for (std::size_t p = 128; p < b_.size();) {
        if (b_.size() - p < 8) break;  // trailing padding
        const Tag t = tag(b_, p, b_.size(), false);
        if (t.type == kMatrix) matrix(b_, t.data, t.data + t.nbytes, 0);
        else if (t.type == kCompressed) compressed(t);
        p = t.next;
      }
    } else {
      v4();
    }
  }

 private:
  static constexpr std::uint32_t kMatrix = 14, kCompressed = 15;
  struct Tag {
    std::uint32_t type;
    std::size_t nbytes, data, next;
  };

  [[noreturn]] void bad(const std::string& what) const {
    throw InputError("cannot read MAT file '" + path_ + "': " + what);
  }
  std::uint32_t u32(const std::string& b, std::size_t at) const {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(b[at + std::size_t(i)])) << (swap_ ? 24 - 8 * i : 8 * i);
    return v;
  }
  unsigned u16(std::size_t at) const {
    const unsigned lo = static_cast<unsigned char>(b_[at]), hi = static_cast<unsigned char>(b_[at + 1]);
    return swap_ ? (lo << 8) | hi : (hi << 8) | lo;
  }
  static std::size_t type_size(std::uint32_t t) {
    switch (t) {
      case 1: case 2: case 16: return 1;     // int8, uint8, utf8
      case 3: case 4: case 17: return 2;     // int16, uint16, utf16
      case 5: case 6: case 7: case 18: return 4;  // int32, uint32, single, utf32
      case 9: case 12: case 13: return 8;    // double, int64, uint64
      default: return 0;
    }
  }
  // The element at p inside [p, end); padded to 8 bytes unless it is a top-level compressed one.
  Tag tag(const std::string& b, std::size_t p, std::size_t end, bool padded = true) const {
    if (p > end || end - p < 8) bad("an element is cut off at byte " + std::to_string(p));
    const std::uint32_t first = u32(b, p);
    if ((first >> 16) != 0) {  // small data element: type and size in one word, data in the next
      const std::size_t n = first >> 16;
      if (n > 4) bad("a small data element of " + std::to_string(n) + " bytes at byte " + std::to_string(p));
      return {first & 0xffff, n, p + 4, p + 8};
    }
    const std::size_t n = u32(b, p + 4), data = p + 8;
    if (n > end - data)
      bad("an element at byte " + std::to_string(p) + " claims " + std::to_string(n) + " bytes, " +
          std::to_string(end - data) + " are left");
    std::size_t next = data + n;
    if (padded || first != kCompressed) next = std::min(end, data + ((n + 7) / 8) * 8);
    return {first, n, data, next};
  }
  void compressed(const Tag& t) {
    // zlib expands at most ~1032:1; anything beyond that (or 256 MiB) is not a real variable
    const std::size_t cap = std::min<std::size_t>(std::size_t(1) << 28, 1100 * t.nbytes + 4096);
    std::string out;
    z_stream z{};
    if (inflateInit(&z) != Z_OK) bad("zlib failed");
    z.next_in = reinterpret_cast<Bytef*>(b_.data() + t.data);
    z.avail_in = static_cast<uInt>(t.nbytes);
    // Inflated straight into `out`, which grows to what the variable's own tag (its first 8
    // bytes) announces: one allocation instead of a copy per doubling, which mattered for a
    // 70 MB variable under the sanitizers (the fuzzer's hang limit).
    std::size_t have = 0;
    int rc = Z_OK;
    while (rc == Z_OK) {
      if (out.size() - have < 65536) {
        std::size_t want = std::max<std::size_t>(2 * out.size(), have + 65536);
        if (have >= 8) want = std::max(want, std::min<std::size_t>(cap + 1, 8 + std::size_t(u32(out, 4))));
        out.resize(std::min(want, cap + 65536));
      }
      z.next_out = reinterpret_cast<Bytef*>(out.data() + have);
      z.avail_out = static_cast<uInt>(out.size() - have);
      rc = inflate(&z, Z_NO_FLUSH);
      have = out.size() - z.avail_out;
      if (have > cap) {
        inflateEnd(&z);
        bad("a compressed variable expands beyond " + std::to_string(cap) + " bytes");
      }
      if (rc == Z_BUF_ERROR && z.avail_in == 0) break;  // truncated stream: check what there is
    }
    out.resize(have);
    inflateEnd(&z);
    if (rc != Z_STREAM_END && rc != Z_BUF_ERROR) bad("a compressed variable is damaged (zlib error " + std::to_string(rc) + ")");
    const Tag m = tag(out, 0, out.size());
    if (m.type != kMatrix) bad("a compressed element holds no matrix");
    matrix(out, m.data, m.data + m.nbytes, 0);
  }
  // Elements needed for n values of the stored type of element t.
  void holds(const Tag& t, std::size_t n, const char* what) const {
    const std::size_t s = type_size(t.type);
    if (s == 0) bad(std::string(what) + ": unknown data type " + std::to_string(t.type));
    if (t.nbytes / s < n) bad(std::string(what) + " holds " + std::to_string(t.nbytes / s) + " values, its size says " + std::to_string(n));
  }
  void matrix(const std::string& b, std::size_t begin, std::size_t end, int depth) {
    if (begin == end) return;  // an empty placeholder
    if (depth > 16) bad("arrays nested more than 16 deep");
    const Tag flags = tag(b, begin, end);
    if (flags.type != 6 || flags.nbytes != 8) bad("an array without its flags");
    const std::uint32_t f = u32(b, flags.data), nzmax = u32(b, flags.data + 4);
    const unsigned cls = f & 0xff;
    const bool is_complex = (f & 0x800) != 0;
    const Tag dims = tag(b, flags.next, end);
    if (dims.type != 5 || dims.nbytes < 8 || dims.nbytes % 4 != 0) bad("an array without valid dimensions");
    std::size_t numel = 1;
    std::vector<std::size_t> d;
    for (std::size_t k = 0; k < dims.nbytes / 4; ++k) {
      const std::int32_t v = static_cast<std::int32_t>(u32(b, dims.data + 4 * k));
      if (v < 0) bad("a negative dimension");
      d.push_back(std::size_t(v));
      if (v != 0 && numel > (std::size_t(1) << 40) / std::size_t(v)) bad("an array of more than 2^40 elements");
      numel *= std::size_t(v);
    }
    const Tag name = tag(b, dims.next, end);
    if (name.type != 1 && name.type != 2) bad("an array without a name element");
    std::size_t p = name.next;
    auto next_matrices = [&](std::size_t count) {
      for (std::size_t i = 0; i < count; ++i) {
        const Tag m = tag(b, p, end);
        if (m.type != kMatrix) bad("a cell or struct element that is not an array");
        matrix(b, m.data, m.data + m.nbytes, depth + 1);
        p = m.next;
      }
    };
    switch (cls) {
      case 1:  // cell
        if (numel > (end - p) / 8) bad("a cell array with more elements than bytes");
        next_matrices(numel);
        break;
      case 2: case 3: {  // struct, object
        if (cls == 3) p = tag(b, p, end).next;  // the class name
        const Tag len = tag(b, p, end);
        if (len.type != 5 || len.nbytes != 4) bad("a struct without its field-name length");
        const std::size_t l = u32(b, len.data);
        const Tag names = tag(b, len.next, end);
        if (l == 0 || l > 4096 || names.nbytes % l != 0) bad("a struct with damaged field names");
        const std::size_t fields = names.nbytes / l;
        p = names.next;
        if (fields != 0 && numel > (end - p) / 8 / fields) bad("a struct with more elements than bytes");
        next_matrices(numel * fields);
        break;
      }
      case 4: case 6: case 7: case 8: case 9: case 10: case 11: case 12: case 13: case 14: case 15: {  // char, numeric
        const Tag re = tag(b, p, end);
        holds(re, numel, "an array's real part");
        if (is_complex) holds(tag(b, re.next, end), numel, "an array's imaginary part");
        break;
      }
      case 5: {  // sparse: ir (nzmax), jc (columns + 1), values
        const Tag ir = tag(b, p, end), jc = tag(b, ir.next, end), pr = tag(b, jc.next, end);
        holds(ir, 0, "a sparse array's row indices");
        if (d.size() < 2) bad("a sparse array without columns");
        holds(jc, d[1] + 1, "a sparse array's column starts");
        holds(pr, 0, "a sparse array's values");
        if (nzmax > ir.nbytes / 4 + 1) bad("a sparse array whose nzmax exceeds its row indices");
        if (is_complex) holds(tag(b, pr.next, end), 0, "a sparse array's imaginary values");
        break;
      }
      default:
        bad("an array of unsupported class " + std::to_string(cls) + " (numeric, char, logical, cell and struct are read)");
    }
  }
  void v4() {
    std::size_t p = 0;
    if (b_.size() < 20) bad("too short for a MAT file");
    while (p < b_.size()) {
      if (b_.size() - p < 20) bad("a MAT 4 header is cut off");
      std::uint32_t type = u32(b_, p);
      if (type > 4999) {
        swap_ = !swap_;
        type = u32(b_, p);
      }
      const unsigned m = type / 1000, o = (type / 100) % 10, prec = (type / 10) % 10, t = type % 10;
      if (type > 4999 || o != 0 || prec > 5 || t > 2) bad("not a MAT 5 file and not a MAT 4 file (type " + std::to_string(type) + ")");
      (void)m;
      const std::size_t rows = u32(b_, p + 4), cols = u32(b_, p + 8), imag = u32(b_, p + 12), namelen = u32(b_, p + 16);
      const std::size_t size[] = {8, 4, 4, 2, 2, 1};
      p += 20;
      if (namelen > b_.size() - p) bad("a MAT 4 name runs past the end of the file");
      p += namelen;
      if (cols != 0 && rows > (std::size_t(1) << 40) / cols) bad("a MAT 4 matrix of more than 2^40 elements");
      const std::size_t bytes = rows * cols * size[prec] * (imag ? 2 : 1);
      if (bytes > b_.size() - p) bad("a MAT 4 matrix claims more data than the file holds");
      p += bytes;
    }
  }

  std::string path_, b_;
  bool swap_ = false;
};

}  // namespace

MatReader::MatReader(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) throw InputError("file not found: '" + path + "'");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read MAT file '" + path + "'");
  std::ostringstream all;
  all << in.rdbuf();
  MatScan(path, all.str()).run();
  mat_ = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat_) throw InputError("cannot read MAT file '" + path + "'");
}

MatReader::~MatReader() {
  if (mat_) Mat_Close(static_cast<mat_t*>(mat_));
}

bool MatReader::has(const std::string& name) const {
  matvar_t* v = Mat_VarReadInfo(static_cast<mat_t*>(mat_), name.c_str());
  if (!v) return false;
  Mat_VarFree(v);
  return true;
}

Eigen::MatrixXd MatReader::matrix(const std::string& name) const {
  matvar_t* v = Mat_VarRead(static_cast<mat_t*>(mat_), name.c_str());
  if (!v) throw InputError(path_ + ": no variable '" + name + "'");
  if (v->rank != 2 || v->isComplex || v->class_type != MAT_C_DOUBLE) {
    Mat_VarFree(v);
    throw InputError(path_ + ": variable '" + name + "' is not a real double matrix");
  }
  const std::size_t rows = v->dims[0], cols = v->dims[1];
  const bool fits = rows == 0 || cols <= v->nbytes / sizeof(double) / rows;
  if (rows * cols > 0 && (!v->data || !fits)) {
    Mat_VarFree(v);
    throw InputError(path_ + ": variable '" + name + "' is damaged (its data do not match its size)");
  }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  if (m.size() > 0) std::memcpy(m.data(), v->data, sizeof(double) * std::size_t(m.size()));
  Mat_VarFree(v);
  return m;
}

double MatReader::scalar(const std::string& name) const {
  // The size from the header first: a scalar's name on a large matrix is refused without reading it.
  if (matvar_t* info = Mat_VarReadInfo(static_cast<mat_t*>(mat_), name.c_str())) {
    std::size_t numel = 1;
    for (int k = 0; k < info->rank; ++k) numel *= info->dims[k];
    Mat_VarFree(info);
    if (numel != 1) throw InputError(path_ + ": variable '" + name + "' must be a scalar");
  }
  auto m = matrix(name);
  if (m.size() != 1) throw InputError(path_ + ": variable '" + name + "' must be a scalar");
  return m(0, 0);
}

}  // namespace hinflow::io
