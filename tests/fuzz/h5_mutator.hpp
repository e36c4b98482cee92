#pragma once
// Structure-aware input for the HDF5 reader fuzz targets.
//
// A template file (the datasets a reader expects, held in memory) is changed by the fuzz input,
// read as a list of operations — drop, resize, retype, rename, duplicate a dataset, put special
// numbers into it (NaN, Inf, huge), replace it by a group, add an unrelated one — and written
// as a valid HDF5 file with the HDF5 library. The fuzzing therefore exercises hinflow's readers
// (src/hinflow/io/h5.cpp and their callers) against every kind of wrong content, which is where
// our bugs can be; the byte-level parsing of HDF5 is libhdf5's (Debian's package, fuzzed
// upstream) and a corrupted byte stream is only reported as "cannot read HDF5 file".
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>

namespace hinflow::fuzz {

struct H5Object {
  enum Kind { Real, Int, Complex, String, WrongCompound, Group, kKinds };
  Kind kind = Real;
  std::string name;
  std::vector<hsize_t> dims;   // rank 0: a scalar
  std::vector<double> values;  // complex: re, im interleaved
};

inline std::size_t element_count(const H5Object& o) {
  std::size_t n = 1;
  for (auto d : o.dims) n *= static_cast<std::size_t>(d);
  return n;
}

inline void fit_values(H5Object& o) {
  const std::size_t want = element_count(o) * (o.kind == H5Object::Complex || o.kind == H5Object::WrongCompound ? 2 : 1);
  const std::vector<double> old = o.values;
  o.values.resize(want);
  for (std::size_t i = old.size(); i < want; ++i) o.values[i] = old.empty() ? 0.0 : old[i % old.size()];
}

// Applies the operations coded in the input; names are drawn from the template's and from dict.
inline void mutate(std::vector<H5Object>& objs, FuzzedDataProvider& in, const std::vector<std::string>& dict) {
  constexpr std::size_t kMaxObjects = 64, kMaxElements = 1 << 14;
  static const double special[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                                   -std::numeric_limits<double>::infinity(), 0.0, -1.0, 1e308, -1e308, 1e15, 0.5,
                                   2147483648.0, 9.3e18, 5e-324};
  auto pick_name = [&]() -> std::string {
    if (!dict.empty() && in.ConsumeBool()) return dict[in.ConsumeIntegralInRange<std::size_t>(0, dict.size() - 1)];
    std::string s = in.ConsumeRandomLengthString(24);
    s.erase(std::remove(s.begin(), s.end(), '\0'), s.end());
    return s.empty() ? "x" : s;
  };
  for (int op = 0; op < 32 && in.remaining_bytes() > 0; ++op) {
    const int code = in.ConsumeIntegralInRange(0, 7);
    if (objs.empty() && code != 6) continue;
    const std::size_t i = objs.empty() ? 0 : in.ConsumeIntegralInRange<std::size_t>(0, objs.size() - 1);
    switch (code) {
      case 0: objs.erase(objs.begin() + static_cast<long>(i)); break;
      case 1: {  // new shape
        auto& o = objs[i];
        o.dims.resize(in.ConsumeIntegralInRange(0, 3));
        for (auto& d : o.dims) d = in.ConsumeIntegralInRange(0, 40);
        if (element_count(o) > kMaxElements) o.dims.assign(1, 1);
        fit_values(o);
        break;
      }
      case 2:
        objs[i].kind = static_cast<H5Object::Kind>(in.ConsumeIntegralInRange<int>(0, H5Object::kKinds - 1));
        fit_values(objs[i]);
        break;
      case 3: {  // special or arbitrary numbers
        auto& o = objs[i];
        if (o.values.empty()) break;
        const std::size_t j = in.ConsumeIntegralInRange<std::size_t>(0, o.values.size() - 1);
        o.values[j] = in.ConsumeBool() ? special[in.ConsumeIntegralInRange<std::size_t>(0, std::size(special) - 1)]
                                       : in.ConsumeFloatingPoint<double>();
        break;
      }
      case 4: objs[i].name = pick_name(); break;
      case 5:
        if (objs.size() < kMaxObjects) {
          H5Object c = objs[i];
          c.name = pick_name();
          objs.push_back(c);
        }
        break;
      case 6:
        if (objs.size() < kMaxObjects) {
          H5Object o;
          o.name = pick_name();
          o.kind = static_cast<H5Object::Kind>(in.ConsumeIntegralInRange<int>(0, H5Object::kKinds - 1));
          o.dims.assign(in.ConsumeIntegralInRange(0, 2), in.ConsumeIntegralInRange(0, 8));
          fit_values(o);
          objs.push_back(o);
        }
        break;
      default:  // empty
        objs[i].dims = {0};
        objs[i].values.clear();
        break;
    }
  }
}

// Writes the objects; those HDF5 refuses (clashing or invalid names) are left out.
inline void write_h5(const std::vector<H5Object>& objs, const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) return;
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  struct C2 {
    double a, b;
  };
  hid_t complex_t = H5Tcreate(H5T_COMPOUND, sizeof(C2));
  H5Tinsert(complex_t, "r", 0, H5T_NATIVE_DOUBLE);
  H5Tinsert(complex_t, "i", sizeof(double), H5T_NATIVE_DOUBLE);
  hid_t wrong_t = H5Tcreate(H5T_COMPOUND, sizeof(C2));
  H5Tinsert(wrong_t, "a", 0, H5T_NATIVE_DOUBLE);
  H5Tinsert(wrong_t, "b", sizeof(double), H5T_NATIVE_DOUBLE);
  hid_t str_t = H5Tcopy(H5T_C_S1);
  H5Tset_size(str_t, 8);
  for (const auto& o : objs) {
    const std::string name = o.name.empty() || o.name[0] != '/' ? "/" + o.name : o.name;
    if (o.kind == H5Object::Group) {
      hid_t g = H5Gcreate2(f, name.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
      if (g >= 0) H5Gclose(g);
      continue;
    }
    hid_t space = o.dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(int(o.dims.size()), o.dims.data(), nullptr);
    if (space < 0) continue;
    hid_t type = o.kind == H5Object::Real      ? H5T_NATIVE_DOUBLE
                 : o.kind == H5Object::Int     ? H5T_NATIVE_INT32
                 : o.kind == H5Object::Complex ? complex_t
                 : o.kind == H5Object::String  ? str_t
                                               : wrong_t;
    hid_t ds = H5Dcreate2(f, name.c_str(), type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    if (ds >= 0) {
      const std::size_t n = element_count(o);
      if (o.kind == H5Object::Int) {
        std::vector<std::int32_t> v(n);
        for (std::size_t k = 0; k < n && k < o.values.size(); ++k) {
          const double x = o.values[k];
          v[k] = std::isfinite(x) ? static_cast<std::int32_t>(std::clamp(x, -2147483648.0, 2147483647.0)) : 0;
        }
        if (n) H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
      } else if (o.kind == H5Object::String) {
        std::vector<char> v(n * 8, 'x');
        if (n) H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
      } else if (n && o.values.size() >= n) {
        H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, o.values.data());
      }
      H5Dclose(ds);
    }
    H5Sclose(space);
  }
  H5Tclose(str_t);
  H5Tclose(wrong_t);
  H5Tclose(complex_t);
  H5Pclose(lcpl);
  H5Fclose(f);
}

inline H5Object real_object(std::string name, std::vector<hsize_t> dims, std::vector<double> v) {
  H5Object o;
  o.name = std::move(name);
  o.dims = std::move(dims);
  o.values = std::move(v);
  fit_values(o);
  return o;
}

}  // namespace hinflow::fuzz
