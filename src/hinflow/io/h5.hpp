#pragma once
// hinflow::io — HDF5 output and input.
//
// Purpose
//   H5Writer writes datasets of doubles and of complex numbers (HDF5 compound
//   {r, i}, the h5py/MATLAB convention), plus string/number attributes, into a
//   temporary file next to the target; commit() closes it and renames it into
//   place, so a reader never sees a half-written file. A writer destroyed without
//   commit() removes its temporary file.
//   write_provenance() stores the resolved configuration, the version and the git
//   revision as root attributes; every file hinflow writes calls it.
//   H5Reader reads the same layouts back.
// Layout
//   Matrices are stored row-major with dims {rows, cols}, as numpy/h5py read them.
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace hinflow::io {

class H5Writer {
 public:
  explicit H5Writer(const std::string& path);
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  void write(const std::string& name, const std::vector<double>& data, const std::vector<std::size_t>& dims);
  void write(const std::string& name, const std::vector<double>& data) { write(name, data, {data.size()}); }
  void write(const std::string& name, const Eigen::MatrixXd& m);
  void write(const std::string& name, const std::vector<std::complex<double>>& data,
             const std::vector<std::size_t>& dims);
  void write(const std::string& name, const Eigen::MatrixXcd& m);
  void write_scalar(const std::string& name, double value);
  /// A 1-D dataset of variable-length UTF-8 strings (h5py reads it as bytes/str objects).
  void write_strings(const std::string& name, const std::vector<std::string>& data);
  /// Creates a group (and parents) such as "/fields/t0001".
  void group(const std::string& name);
  /// Attribute on an object ("/" for the file root).
  void attr(const std::string& object, const std::string& name, const std::string& value);
  void attr(const std::string& object, const std::string& name, double value);
  void commit();
  const std::string& path() const { return path_; }

 private:
  long long file_ = -1;
  std::string path_, tmp_;
  bool committed_ = false;
};

/// Root attributes: hinflow_version, git_revision, configuration (TOML), created (UTC), command.
void write_provenance(H5Writer& w, const std::string& resolved_toml);
/// The command line, set once by main(), recorded in outputs.
void set_command_line(int argc, char** argv);
const std::string& command_line();

/// Every read checks what it reads: the object is a dataset, of real numbers (read, read_matrix,
/// read_scalar) or of {r, i} compounds (read_complex*), with no more elements than the file can
/// hold; anything else is an InputError naming the file and the dataset (never a crash).
class H5Reader {
 public:
  explicit H5Reader(const std::string& path);  // InputError if missing/unreadable
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;
  bool exists(const std::string& name) const;
  std::vector<std::size_t> dims(const std::string& name) const;
  std::vector<double> read(const std::string& name) const;
  /// A dataset that holds exactly one number (a scalar or a one-element array).
  double read_scalar(const std::string& name) const;
  Eigen::MatrixXd read_matrix(const std::string& name) const;
  std::vector<std::complex<double>> read_complex(const std::string& name) const;
  Eigen::MatrixXcd read_complex_matrix(const std::string& name) const;
  /// A 1-D dataset of strings (variable or fixed length).
  std::vector<std::string> read_strings(const std::string& name) const;
  /// A fixed-length or variable-length (h5py) string attribute.
  std::string attr_string(const std::string& object, const std::string& name) const;
  const std::string& path() const { return path_; }

 private:
  /// Opens a dataset after checking it exists and is one; the caller closes it.
  long long open_dataset(const std::string& name) const;
  long long file_ = -1;
  std::string path_;
};

}  // namespace hinflow::io
