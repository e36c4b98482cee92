#pragma once
// hinflow::io — MATLAB/Octave .mat files (MAT 5, readable by load() in both).
//
// MatWriter writes real matrices, scalars and strings (char arrays) to a temporary
// file and renames it on commit(). MatReader reads real matrices by name; a missing
// variable is an InputError naming the file and the variable.
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace hinflow::io {

class MatWriter {
 public:
  explicit MatWriter(const std::string& path);
  ~MatWriter();
  MatWriter(const MatWriter&) = delete;
  MatWriter& operator=(const MatWriter&) = delete;
  void write(const std::string& name, const Eigen::MatrixXd& m);
  void write(const std::string& name, double value);
  void write(const std::string& name, const std::string& text);
  /// Variables hinflow_version, git_revision, configuration.
  void provenance(const std::string& resolved_toml);
  void commit();

 private:
  void* mat_ = nullptr;
  std::string path_, tmp_;
  bool committed_ = false;
};

class MatReader {
 public:
  explicit MatReader(const std::string& path);
  ~MatReader();
  MatReader(const MatReader&) = delete;
  MatReader& operator=(const MatReader&) = delete;
  bool has(const std::string& name) const;
  /// A real double matrix (scalars are 1x1). InputError if absent or not real numeric.
  Eigen::MatrixXd matrix(const std::string& name) const;
  double scalar(const std::string& name) const;
  const std::string& path() const { return path_; }

 private:
  void* mat_ = nullptr;
  std::string path_;
};

}  // namespace hinflow::io
