#include "hinflow/io/h5.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <algorithm>
#include <filesystem>

#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/version.hpp"

namespace hinflow::io {
namespace {

struct Complex {
  double r, i;
};

hid_t complex_type() {
  hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(Complex));
  H5Tinsert(t, "r", HOFFSET(Complex, r), H5T_NATIVE_DOUBLE);
  H5Tinsert(t, "i", HOFFSET(Complex, i), H5T_NATIVE_DOUBLE);
  return t;
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5 error: " + what);
}

void ensure_parents(hid_t file, const std::string& name) {
  std::size_t pos = 1;
  while ((pos = name.find('/', pos)) != std::string::npos) {
    std::string g = name.substr(0, pos);
    if (H5Lexists(file, g.c_str(), H5P_DEFAULT) <= 0) {
      hid_t gid = H5Gcreate2(file, g.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      check(static_cast<herr_t>(gid), "create group " + g);
      H5Gclose(gid);
    }
    ++pos;
  }
}

std::string abs_name(const std::string& n) { return n.empty() || n[0] != '/' ? "/" + n : n; }

std::string g_command_line;

}  // namespace

void set_command_line(int argc, char** argv) {
  g_command_line.clear();
  for (int i = 0; i < argc; ++i) {
    if (i) g_command_line += ' ';
    g_command_line += argv[i];
  }
}
const std::string& command_line() { return g_command_line; }

H5Writer::H5Writer(const std::string& path) : path_(path), tmp_(temporary_name(path)) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw InputError("cannot create output file '" + path + "'");
}

H5Writer::~H5Writer() {
  if (file_ >= 0) H5Fclose(file_);
  if (!committed_) std::remove(tmp_.c_str());
}

void H5Writer::write(const std::string& name_in, const std::vector<double>& data,
                     const std::vector<std::size_t>& dims) {
  std::string name = abs_name(name_in);
  ensure_parents(file_, name);
  std::vector<hsize_t> d(dims.begin(), dims.end());
  hid_t space = H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
  hid_t ds = H5Dcreate2(file_, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(static_cast<herr_t>(ds), "create " + name);
  check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "write " + name);
  H5Dclose(ds);
  H5Sclose(space);
}

void H5Writer::write(const std::string& name, const Eigen::MatrixXd& m) {
  std::vector<double> buf(static_cast<std::size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) buf[static_cast<std::size_t>(i * m.cols() + j)] = m(i, j);
  write(name, buf, {static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols())});
}

void H5Writer::write(const std::string& name_in, const std::vector<std::complex<double>>& data,
                     const std::vector<std::size_t>& dims) {
  std::string name = abs_name(name_in);
  ensure_parents(file_, name);
  std::vector<hsize_t> d(dims.begin(), dims.end());
  hid_t space = H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
  hid_t t = complex_type();
  hid_t ds = H5Dcreate2(file_, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(static_cast<herr_t>(ds), "create " + name);
  check(H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "write " + name);
  H5Dclose(ds);
  H5Tclose(t);
  H5Sclose(space);
}

void H5Writer::write(const std::string& name, const Eigen::MatrixXcd& m) {
  std::vector<std::complex<double>> buf(static_cast<std::size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) buf[static_cast<std::size_t>(i * m.cols() + j)] = m(i, j);
  write(name, buf, {static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols())});
}

void H5Writer::write_scalar(const std::string& name, double value) {
  std::string n = abs_name(name);
  ensure_parents(file_, n);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t ds = H5Dcreate2(file_, n.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(static_cast<herr_t>(ds), "create " + n);
  check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value), "write " + n);
  H5Dclose(ds);
  H5Sclose(space);
}

void H5Writer::write_strings(const std::string& name_in, const std::vector<std::string>& data) {
  std::string name = abs_name(name_in);
  ensure_parents(file_, name);
  hsize_t n = data.size();
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  hid_t ds = H5Dcreate2(file_, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(static_cast<herr_t>(ds), "create " + name);
  std::vector<const char*> ptrs;
  for (const auto& v : data) ptrs.push_back(v.c_str());
  if (n > 0) check(H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()), "write " + name);
  H5Dclose(ds);
  H5Tclose(t);
  H5Sclose(space);
}

void H5Writer::group(const std::string& name) { ensure_parents(file_, abs_name(name) + "/"); }

void H5Writer::attr(const std::string& object, const std::string& name, const std::string& value) {
  hid_t obj = H5Oopen(file_, object.c_str(), H5P_DEFAULT);
  check(static_cast<herr_t>(obj), "open " + object);
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, value.size() + 1);
  H5Tset_strpad(t, H5T_STR_NULLTERM);
  hid_t space = H5Screate(H5S_SCALAR);
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  hid_t a = H5Acreate2(obj, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, t, value.c_str()), "attribute " + name);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(t);
  H5Oclose(obj);
}

void H5Writer::attr(const std::string& object, const std::string& name, double value) {
  hid_t obj = H5Oopen(file_, object.c_str(), H5P_DEFAULT);
  check(static_cast<herr_t>(obj), "open " + object);
  hid_t space = H5Screate(H5S_SCALAR);
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  hid_t a = H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "attribute " + name);
  H5Aclose(a);
  H5Sclose(space);
  H5Oclose(obj);
}

void H5Writer::commit() {
  if (committed_) return;
  H5Fclose(file_);
  file_ = -1;
  commit_temporary(tmp_, path_);
  committed_ = true;
}

void write_provenance(H5Writer& w, const std::string& resolved_toml) {
  w.attr("/", "hinflow_version", version());
  w.attr("/", "git_revision", git_revision());
  w.attr("/", "configuration", resolved_toml);
  w.attr("/", "created_utc", utc_timestamp());
  w.attr("/", "command", command_line());
}

H5Reader::H5Reader(const std::string& path) : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (!std::filesystem::exists(path)) throw InputError("file not found: '" + path + "'");
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw InputError("cannot read HDF5 file '" + path + "'");
}

H5Reader::~H5Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

bool H5Reader::exists(const std::string& name) const {
  std::string n = abs_name(name);
  if (n == "/") return true;
  std::size_t pos = 1;
  while ((pos = n.find('/', pos)) != std::string::npos) {
    if (H5Lexists(file_, n.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
    ++pos;
  }
  return H5Lexists(file_, n.c_str(), H5P_DEFAULT) > 0;
}

namespace {

// Closes an HDF5 identifier at scope exit.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

// Elements of a dataspace; InputError if they overflow or exceed what the file can hold.
std::size_t element_count(hid_t ds, hid_t space, std::size_t element_size, const std::string& what) {
  const int nd = H5Sget_simple_extent_ndims(space);
  if (nd < 0) throw InputError(what + " has an unreadable shape");
  std::vector<hsize_t> d(static_cast<std::size_t>(nd));
  if (nd > 0 && H5Sget_simple_extent_dims(space, d.data(), nullptr) < 0) throw InputError(what + " has an unreadable shape");
  if (H5Sget_simple_extent_type(space) == H5S_NULL) return 0;
  std::size_t n = 1;
  for (auto v : d) {
    if (v != 0 && n > (std::size_t(1) << 40) / v) throw InputError(what + " is too large");
    n *= static_cast<std::size_t>(v);
  }
  // Uncompressed data must be stored in full; allow compression up to 1000x (and 1 MiB of fill).
  const hsize_t stored = H5Dget_storage_size(ds);
  if (n * element_size > std::max<hsize_t>(hsize_t(1) << 20, 1000 * stored))
    throw InputError(what + " claims " + std::to_string(n) + " elements but stores " + std::to_string(stored) + " bytes");
  return n;
}

bool is_complex_type(hid_t t) {
  if (H5Tget_class(t) != H5T_COMPOUND || H5Tget_nmembers(t) != 2) return false;
  for (unsigned m = 0; m < 2; ++m) {
    char* name = H5Tget_member_name(t, m);
    const bool ok = name && std::string(name) == (m == 0 ? "r" : "i");
    if (name) H5free_memory(name);
    const H5T_class_t c = H5Tget_member_class(t, m);
    if (!ok || (c != H5T_FLOAT && c != H5T_INTEGER)) return false;
  }
  return true;
}

}  // namespace

long long H5Reader::open_dataset(const std::string& name) const {
  if (!exists(name)) throw InputError(path_ + ": no dataset '" + name + "'");
  hid_t obj = H5Oopen(file_, abs_name(name).c_str(), H5P_DEFAULT);
  if (obj < 0) throw InputError(path_ + ": cannot open '" + name + "'");
  if (H5Iget_type(obj) != H5I_DATASET) {
    H5Oclose(obj);
    throw InputError(path_ + ": '" + name + "' is not a dataset");
  }
  return obj;
}

std::vector<std::size_t> H5Reader::dims(const std::string& name) const {
  Handle ds{open_dataset(name), H5Dclose};
  Handle space{H5Dget_space(ds.id), H5Sclose};
  const int nd = space.id < 0 ? -1 : H5Sget_simple_extent_ndims(space.id);
  if (nd < 0) throw InputError(path_ + ": dataset '" + name + "' has an unreadable shape");
  std::vector<hsize_t> d(static_cast<std::size_t>(nd));
  if (nd > 0) H5Sget_simple_extent_dims(space.id, d.data(), nullptr);
  return {d.begin(), d.end()};
}

std::vector<double> H5Reader::read(const std::string& name) const {
  Handle ds{open_dataset(name), H5Dclose};
  Handle type{H5Dget_type(ds.id), H5Tclose};
  const H5T_class_t c = type.id < 0 ? H5T_NO_CLASS : H5Tget_class(type.id);
  if (c != H5T_FLOAT && c != H5T_INTEGER) throw InputError(path_ + ": dataset '" + name + "' is not real numbers");
  Handle space{H5Dget_space(ds.id), H5Sclose};
  const std::size_t n = element_count(ds.id, space.id, sizeof(double), path_ + ": dataset '" + name + "'");
  std::vector<double> out(n);
  if (n > 0 && H5Dread(ds.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw InputError(path_ + ": cannot read dataset '" + name + "'");
  return out;
}

double H5Reader::read_scalar(const std::string& name) const {
  const auto v = read(name);
  if (v.size() != 1)
    throw InputError(path_ + ": dataset '" + name + "' must hold one number, it holds " + std::to_string(v.size()));
  return v[0];
}

Eigen::MatrixXd H5Reader::read_matrix(const std::string& name) const {
  auto d = dims(name);
  auto v = read(name);
  if (d.size() > 2) throw InputError(path_ + ": dataset '" + name + "' has rank " + std::to_string(d.size()) + ", expected a matrix");
  Eigen::Index r = d.size() > 0 ? static_cast<Eigen::Index>(d[0]) : 1;
  Eigen::Index c = d.size() > 1 ? static_cast<Eigen::Index>(d[1]) : 1;
  if (static_cast<std::size_t>(r * c) != v.size()) throw InputError(path_ + ": dataset '" + name + "' has an inconsistent shape");
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) m(i, j) = v[static_cast<std::size_t>(i * c + j)];
  return m;
}

std::vector<std::complex<double>> H5Reader::read_complex(const std::string& name) const {
  Handle ds{open_dataset(name), H5Dclose};
  Handle type{H5Dget_type(ds.id), H5Tclose};
  if (type.id < 0 || !is_complex_type(type.id))
    throw InputError(path_ + ": dataset '" + name + "' is not complex ({r, i} compound)");
  Handle space{H5Dget_space(ds.id), H5Sclose};
  const std::size_t n = element_count(ds.id, space.id, sizeof(Complex), path_ + ": dataset '" + name + "'");
  std::vector<std::complex<double>> out(n);
  Handle t{complex_type(), H5Tclose};
  if (n > 0 && H5Dread(ds.id, t.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw InputError(path_ + ": cannot read dataset '" + name + "'");
  return out;
}

Eigen::MatrixXcd H5Reader::read_complex_matrix(const std::string& name) const {
  auto d = dims(name);
  auto v = read_complex(name);
  if (d.size() > 2) throw InputError(path_ + ": dataset '" + name + "' has rank " + std::to_string(d.size()) + ", expected a matrix");
  Eigen::Index r = d.size() > 0 ? static_cast<Eigen::Index>(d[0]) : 1;
  Eigen::Index c = d.size() > 1 ? static_cast<Eigen::Index>(d[1]) : 1;
  if (static_cast<std::size_t>(r * c) != v.size()) throw InputError(path_ + ": dataset '" + name + "' has an inconsistent shape");
  Eigen::MatrixXcd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) m(i, j) = v[static_cast<std::size_t>(i * c + j)];
  return m;
}

std::vector<std::string> H5Reader::read_strings(const std::string& name) const {
  auto d = dims(name);
  std::size_t n = d.empty() ? 1 : d[0];
  hid_t ds = H5Dopen2(file_, abs_name(name).c_str(), H5P_DEFAULT);
  hid_t ft = H5Dget_type(ds);
  std::vector<std::string> out;
  if (H5Tget_class(ft) != H5T_STRING) {
    H5Tclose(ft);
    H5Dclose(ds);
    throw InputError(path_ + ": dataset '" + name + "' does not hold strings");
  }
  if (H5Tis_variable_str(ft) > 0) {
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5Tget_cset(ft));
    std::vector<char*> ptrs(n, nullptr);
    if (n > 0) check(H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()), "read " + name);
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    hid_t space = H5Dget_space(ds);
    if (n > 0) H5Dvlen_reclaim(t, space, H5P_DEFAULT, ptrs.data());
    H5Sclose(space);
    H5Tclose(t);
  } else {
    const std::size_t len = H5Tget_size(ft);
    std::vector<char> buf(n * len);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, len);
    if (n > 0) check(H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "read " + name);
    for (std::size_t i = 0; i < n; ++i) {
      std::string s(buf.data() + i * len, len);
      if (auto z = s.find('\0'); z != std::string::npos) s.resize(z);
      out.push_back(s);
    }
    H5Tclose(t);
  }
  H5Tclose(ft);
  H5Dclose(ds);
  return out;
}

std::string H5Reader::attr_string(const std::string& object, const std::string& name) const {
  const std::string missing = path_ + ": no attribute '" + name + "' on '" + object + "'";
  if (!exists(object)) throw InputError(missing);
  Handle obj{H5Oopen(file_, object.c_str(), H5P_DEFAULT), H5Oclose};
  if (obj.id < 0 || H5Aexists(obj.id, name.c_str()) <= 0) throw InputError(missing);
  Handle a{H5Aopen(obj.id, name.c_str(), H5P_DEFAULT), H5Aclose};
  Handle t{a.id < 0 ? -1 : H5Aget_type(a.id), H5Tclose};
  Handle space{a.id < 0 ? -1 : H5Aget_space(a.id), H5Sclose};
  const std::string bad = path_ + ": attribute '" + name + "' on '" + object + "' is not a string";
  if (t.id < 0 || space.id < 0 || H5Tget_class(t.id) != H5T_STRING || H5Sget_simple_extent_npoints(space.id) != 1)
    throw InputError(bad);
  std::string s;
  if (H5Tis_variable_str(t.id) > 0) {  // h5py's default
    Handle mt{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(mt.id, H5T_VARIABLE);
    char* p = nullptr;
    if (H5Aread(a.id, mt.id, &p) < 0) throw InputError(bad);
    if (p) s = p;
    H5free_memory(p);
  } else {
    const std::size_t n = H5Tget_size(t.id);
    if (n == 0 || n > (std::size_t(1) << 30)) throw InputError(bad);
    s.assign(n, '\0');
    Handle mt{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(mt.id, n);
    if (H5Aread(a.id, mt.id, s.data()) < 0) throw InputError(bad);
  }
  if (auto z = s.find('\0'); z != std::string::npos) s.resize(z);
  return s;
}

}  // namespace hinflow::io
