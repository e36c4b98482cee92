#include "hinflow/io/matfile.hpp"

#include <matio.h>

#include <cstdio>
#include <filesystem>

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

MatReader::MatReader(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) throw InputError("file not found: '" + path + "'");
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
  Eigen::MatrixXd m(static_cast<Eigen::Index>(v->dims[0]), static_cast<Eigen::Index>(v->dims[1]));
  const double* d = static_cast<const double*>(v->data);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = d[k];
  Mat_VarFree(v);
  return m;
}

double MatReader::scalar(const std::string& name) const {
  auto m = matrix(name);
  if (m.size() != 1) throw InputError(path_ + ": variable '" + name + "' must be a scalar");
  return m(0, 0);
}

}  // namespace hinflow::io
