// HDF5, .mat, JSON and atomic writes (src/hinflow/io): round trips of every layout hinflow
// writes (values compared exactly: no arithmetic happens), provenance, no half-written file
// visible, and an InputError naming the file for every kind of bad file. Deterministic.
#include <gtest/gtest.h>

#include "error_of.hpp"

#include <complex>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include <unistd.h>
#include <zlib.h>

#include <algorithm>

#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/io/matfile.hpp"

using namespace hinflow;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() : path(fs::temp_directory_path() / ("hinflow_test_io_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
  // every entry of the folder (hidden temporaries included)
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
};

Eigen::MatrixXd sample_matrix(int r, int c) {
  Eigen::MatrixXd m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = 10.0 * i + j + 0.25;  // m(i, j) encodes its position
  return m;
}

}  // namespace

TEST(H5, RoundTripOfEveryLayout) {
  TempDir d;
  const std::string p = d.file("a.h5");
  const Eigen::MatrixXd m = sample_matrix(3, 4);
  Eigen::MatrixXcd z(2, 3);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) z(i, j) = {i + 0.5, -j - 0.125};
  {
    io::H5Writer w(p);
    w.write("v", std::vector<double>{1.5, -2.0, 1e-300});
    w.write("/g/sub/m", m);
    w.write("z", z);
    w.write("zv", std::vector<std::complex<double>>{{1, 2}, {3, 4}}, {2});
    w.write_scalar("/s", 42.0);
    w.group("/empty/group");
    w.attr("/", "name", std::string("value with spaces"));
    w.attr("/g/sub/m", "scale", 2.5);
    io::write_provenance(w, "[a]\nx = 1\n");
    w.commit();
  }
  EXPECT_EQ(d.entries(), (std::vector<std::string>{"a.h5"}));  // no temporary left
  io::H5Reader r(p);
  EXPECT_EQ(r.read("v"), (std::vector<double>{1.5, -2.0, 1e-300}));
  EXPECT_EQ(r.dims("/g/sub/m"), (std::vector<std::size_t>{3, 4}));  // row-major, as h5py reads it
  EXPECT_EQ(r.read("/g/sub/m")[1], m(0, 1));
  EXPECT_EQ(r.read_matrix("/g/sub/m"), m);
  EXPECT_EQ(r.read_complex_matrix("z"), z);
  EXPECT_EQ(r.read_complex("zv"), (std::vector<std::complex<double>>{{1, 2}, {3, 4}}));
  EXPECT_EQ(r.read_scalar("s"), 42.0);
  EXPECT_TRUE(r.exists("/empty/group"));
  EXPECT_FALSE(r.exists("/empty/nothing"));
  EXPECT_FALSE(r.exists("/no/such/path"));
  EXPECT_EQ(r.attr_string("/", "name"), "value with spaces");
  EXPECT_EQ(r.attr_string("/", "configuration"), "[a]\nx = 1\n");
  for (const char* a : {"hinflow_version", "git_revision", "created_utc", "command"})
    EXPECT_NO_THROW(r.attr_string("/", a)) << a;
}

TEST(H5, AWriterDestroyedWithoutCommitLeavesNothing) {
  TempDir d;
  {
    io::H5Writer w(d.file("b.h5"));
    w.write("v", std::vector<double>{1.0});
    EXPECT_EQ(d.entries().size(), 1u);  // the hidden temporary while writing
    EXPECT_FALSE(fs::exists(d.file("b.h5")));
  }
  EXPECT_TRUE(d.entries().empty());
}

TEST(H5, BadFilesAndMissingDataAreInputErrorsNamingTheFile) {
  TempDir d;
  const std::string p = d.file("c.h5");
  {
    io::H5Writer w(p);
    w.write("real", std::vector<double>{1, 2});
    w.write("empty", std::vector<double>{}, {0});
    w.write("z", std::vector<std::complex<double>>{{1, 2}}, {1});
    w.group("grp");
    w.commit();
  }
  io::H5Reader r(p);
  EXPECT_EQ(error_of([&] { r.read("nothing"); }), p + ": no dataset 'nothing'");
  EXPECT_EQ(error_of([&] { r.read("grp"); }), p + ": 'grp' is not a dataset");
  EXPECT_EQ(error_of([&] { r.read("z"); }), p + ": dataset 'z' is not real numbers");
  EXPECT_EQ(error_of([&] { r.read_complex("real"); }), p + ": dataset 'real' is not complex ({r, i} compound)");
  EXPECT_EQ(error_of([&] { r.read_scalar("empty"); }), p + ": dataset 'empty' must hold one number, it holds 0");
  EXPECT_EQ(error_of([&] { r.read_scalar("real"); }), p + ": dataset 'real' must hold one number, it holds 2");
  EXPECT_EQ(error_of([&] { r.attr_string("/", "nothing"); }), p + ": no attribute 'nothing' on '/'");
  EXPECT_EQ(error_of([&] { r.attr_string("/nowhere", "x"); }), p + ": no attribute 'x' on '/nowhere'");
  EXPECT_EQ(error_of([] { io::H5Reader("/nonexistent/f.h5"); }), "file not found: '/nonexistent/f.h5'");
  std::ofstream(d.file("text.h5")) << "not an HDF5 file\n";
  EXPECT_EQ(error_of([&] { io::H5Reader(d.file("text.h5")); }), "cannot read HDF5 file '" + d.file("text.h5") + "'");
  std::ofstream(d.file("plain")) << "x";
  EXPECT_EQ(error_of([&] { io::H5Writer w(d.file("plain") + "/x.h5"); }), "cannot create directory '" + d.file("plain") + "'");
}

TEST(Mat, RoundTripAndErrors) {
  TempDir d;
  const std::string p = d.file("k.mat");
  const Eigen::MatrixXd m = sample_matrix(3, 2);
  {
    io::MatWriter w(p);
    w.write("A", m);
    w.write("s", 3.5);
    w.write("E", Eigen::MatrixXd(0, 0));
    w.write("text", std::string("hello"));
    w.provenance("[x]\n");
    w.commit();
  }
  EXPECT_EQ(d.entries(), (std::vector<std::string>{"k.mat"}));
  io::MatReader r(p);
  EXPECT_EQ(r.matrix("A"), m);
  EXPECT_EQ(r.scalar("s"), 3.5);
  EXPECT_EQ(r.matrix("E").size(), 0);
  EXPECT_TRUE(r.has("configuration"));
  EXPECT_FALSE(r.has("missing"));
  EXPECT_EQ(error_of([&] { r.matrix("missing"); }), p + ": no variable 'missing'");
  EXPECT_EQ(error_of([&] { r.matrix("text"); }), p + ": variable 'text' is not a real double matrix");
  EXPECT_EQ(error_of([&] { r.scalar("A"); }), p + ": variable 'A' must be a scalar");
  EXPECT_EQ(error_of([] { io::MatReader("/nonexistent/k.mat"); }), "file not found: '/nonexistent/k.mat'");
  std::ofstream(d.file("bad.mat")) << "MATLAB 5.0 MAT-file, but nothing else\n";
  EXPECT_EQ(error_of([&] { io::MatReader(d.file("bad.mat")); }).rfind("cannot read MAT file '" + d.file("bad.mat") + "': ", 0), 0u);
  {
    io::MatWriter w(d.file("uncommitted.mat"));
    w.write("A", m);
  }
  EXPECT_EQ(d.entries(), (std::vector<std::string>{"bad.mat", "k.mat"}));
}

// Files written by Octave 7.3 (save -v7: compressed, -v6, -v4; committed under
// tests/fuzz/corpus/mat, where they also seed the fuzzer), with a struct, a cell and a sparse
// matrix beside the model: the structural check before matio must accept every real file.
TEST(Mat, ReadsFilesWrittenByOctave) {
  Eigen::MatrixXd a(3, 3), d(2, 2);
  a << -1, .5, 0, 0, -2, .1, .3, 0, -.5;
  d << 0, 0, 0, .1;
  for (const char* f : {"octave_v7.mat", "octave_v6.mat", "octave_v4.mat"}) {
    SCOPED_TRACE(f);
    io::MatReader r(std::string(HINFLOW_SOURCE_DIR) + "/tests/fuzz/corpus/mat/" + f);
    EXPECT_EQ(r.matrix("A"), a);
    EXPECT_EQ(r.matrix("D"), d);
    EXPECT_EQ(r.matrix("B").rows(), 3);
    if (std::string(f) == "octave_v7.mat") {
      EXPECT_EQ(r.scalar("nmeas"), 1.0);
      EXPECT_TRUE(r.has("info"));
      EXPECT_EQ(error_of([&] { r.matrix("info"); }), r.path() + ": variable 'info' is not a real double matrix");
    }
  }
}

TEST(Mat, DamagedHeadersAreRefusedBeforeMatioAllocates) {
  TempDir d;
  const std::string ok = d.file("ok.mat");
  {
    io::MatWriter w(ok);
    w.write("A", sample_matrix(2, 2));
    w.commit();
  }
  std::ifstream in(ok, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto patched = [&](std::size_t at, std::uint32_t v) {
    std::string b = bytes;
    for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = char((v >> (8 * i)) & 0xff);
    const std::string p = d.file("p.mat");
    std::ofstream(p, std::ios::binary) << b;
    return error_of([&] { io::MatReader r(p); (void)r.matrix("A"); });
  };
  // layout after the 128-byte header: matrix tag (type, bytes), flags tag + 8, dims tag + 8, ...
  EXPECT_NE(patched(132, 0x7fffffff).find("claims 2147483647 bytes"), std::string::npos);  // the matrix element
  EXPECT_NE(patched(160, 100000).find("holds"), std::string::npos);   // dims 100000 x 2 in 32 bytes of data
  EXPECT_NE(patched(160, 0x80000000u).find("negative dimension"), std::string::npos);
  EXPECT_NE(patched(124, 0x4d490300).find("unknown MAT 5 version 768"), std::string::npos);
  EXPECT_EQ(patched(0, 0x58585858), "");  // the header text is free
}

// The same file with every variable deflated (as MATLAB's default -v7 writes it; each element
// compressed on its own with zlib here, a second writer beside matio's) reads back identical.
// A 300 x 200 matrix inflates to 480 kB, several of the reader's 64 kB steps.
TEST(Mat, CompressedVariablesReadAsTheUncompressedOnes) {
  TempDir d;
  const std::string plain = d.file("plain.mat"), packed = d.file("packed.mat");
  const Eigen::MatrixXd big = sample_matrix(300, 200), one = sample_matrix(1, 1);
  {
    io::MatWriter w(plain);
    w.write("A", big);
    w.write("n", one);
    w.commit();
  }
  std::ifstream in(plain, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string out = bytes.substr(0, 128);
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(bytes[at + std::size_t(i)])) << (8 * i);
    return v;
  };
  auto put32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
  };
  int variables = 0;
  for (std::size_t p = 128; p + 8 <= bytes.size(); ++variables) {
    const std::size_t n = 8 + u32(p + 4);  // the whole element, tag included
    uLongf zn = compressBound(uLong(n));
    std::string z(zn, '\0');
    ASSERT_EQ(compress(reinterpret_cast<Bytef*>(z.data()), &zn, reinterpret_cast<const Bytef*>(bytes.data() + p), uLong(n)), Z_OK);
    put32(15);  // miCOMPRESSED
    put32(std::uint32_t(zn));
    out.append(z.data(), zn);
    p += n;
  }
  ASSERT_EQ(variables, 2);  // A and n (MatWriter adds the provenance strings only when asked)
  std::ofstream(packed, std::ios::binary) << out;
  ASSERT_LT(fs::file_size(packed), fs::file_size(plain));
  io::MatReader r(packed);
  EXPECT_EQ(r.matrix("A"), big);
  EXPECT_EQ(r.scalar("n"), one(0, 0));
  // a scalar asked for by the name of a large matrix: refused from its header
  EXPECT_EQ(error_of([&] { (void)r.scalar("A"); }), packed + ": variable 'A' must be a scalar");
}

// No data at all and 2e9 columns: read as such, at once (Eigen's allFinite used to walk the
// empty columns one by one: 42 s under the sanitizers, the fuzzer's first hang).
TEST(Mat, EmptyMatrixWithBillionsOfColumns) {
  io::MatReader r(std::string(HINFLOW_SOURCE_DIR) + "/tests/fuzz/corpus/mat/wide_empty.mat");
  EXPECT_EQ(r.matrix("D").rows(), 0);
  EXPECT_EQ(r.matrix("D").cols(), 2000000000);
}

TEST(Atomic, TextAndJsonAppearWholeOrNotAtAll) {
  TempDir d;
  const std::string p = d.file("sub/dir/out.txt");
  io::write_text_atomic(p, "line 1\nline 2\n");
  std::ifstream in(p);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(all, "line 1\nline 2\n");
  const std::string tmp = io::temporary_name(p);
  EXPECT_EQ(fs::path(tmp).parent_path(), fs::path(p).parent_path());  // same folder: rename is atomic
  EXPECT_EQ(fs::path(tmp).filename().string().rfind(".out.txt.tmp.", 0), 0u);
  EXPECT_EQ(io::utc_timestamp().size(), 20u);  // 2026-12-12T09:51:41Z

  io::Json j;
  j["x"] = 1.25;
  j["list"] = {1, 2, 3};
  io::add_provenance(j, "[a]\n");
  io::write_json(d.file("s.json"), j);
  std::ifstream js(d.file("s.json"));
  const io::Json back = io::Json::parse(js);
  EXPECT_EQ(back["x"].get<double>(), 1.25);
  EXPECT_EQ(back["list"].size(), 3u);
  EXPECT_EQ(back["configuration"].get<std::string>(), "[a]\n");
  EXPECT_TRUE(back.contains("hinflow_version") && back.contains("git_revision"));

  fs::create_directories(d.path / "ro");
  fs::permissions(d.path / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() != 0) {  // root writes anywhere
    EXPECT_EQ(error_of([&] { io::write_text_atomic((d.path / "ro" / "x.txt").string(), "x"); }),
              "cannot write output file '" + (d.path / "ro" / "x.txt").string() + "'");
  }
  fs::permissions(d.path / "ro", fs::perms::owner_all);
  std::ofstream(d.file("file")) << "x";
  EXPECT_EQ(error_of([&] { io::ensure_directory(d.file("file") + "/sub"); }),
            "cannot create directory '" + d.file("file") + "/sub'");
}
