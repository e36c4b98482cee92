#pragma once
// hinflow::control::StateSpace — continuous-time LTI model x' = Ax + Bu, y = Cx + Du.
//
// Generic: the control stage knows state-space models and frequency data, nothing
// about channels. Operations on models (series, parallel, feedback, append, LFT),
// synthesis, reduction and norms live in their own headers of this stage.
//
// Frequency data convention (FrequencyResponse): data[k] is the outputs x inputs
// matrix at omega[k] (rad per unit time).
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace hinflow::control {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;

  StateSpace() = default;
  StateSpace(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::MatrixXd c, Eigen::MatrixXd d);
  /// A static gain (no states).
  static StateSpace gain(const Eigen::MatrixXd& d);

  int states() const { return static_cast<int>(A.rows()); }
  int inputs() const { return static_cast<int>(D.cols()); }
  int outputs() const { return static_cast<int>(D.rows()); }

  /// G(s) = C (sI - A)^{-1} B + D.
  Eigen::MatrixXcd eval(std::complex<double> s) const;
  /// Throws std::invalid_argument when the matrix sizes are inconsistent.
  void check() const;
};

struct FrequencyResponse {
  std::vector<double> omega;
  std::vector<Eigen::MatrixXcd> data;  ///< data[k]: outputs x inputs at j*omega[k]
  static FrequencyResponse of(const StateSpace& g, const std::vector<double>& omega);
};

/// Reads variables A, B, C, D from a .mat file. InputError naming the file for a missing
/// variable, inconsistent shapes or entries that are not finite.
StateSpace read_statespace_mat(const std::string& path);
/// The same from the datasets A, B, C, D of an HDF5 file (as write_statespace_h5 writes them).
StateSpace read_statespace_h5(const std::string& path);
/// By extension: .h5 / .hdf5 -> read_statespace_h5, anything else -> read_statespace_mat.
StateSpace read_statespace(const std::string& path);
/// Writes A, B, C, D plus provenance (and any extra scalars) to a .mat file, atomically.
void write_statespace_mat(const std::string& path, const StateSpace& g, const std::string& resolved_toml,
                          const std::vector<std::pair<std::string, double>>& extra = {});

/// Writes datasets A, B, C, D (row-major, h5py layout), any extra scalars as root
/// attributes, and the provenance attributes (io::write_provenance) to an HDF5 file,
/// atomically.
void write_statespace_h5(const std::string& path, const StateSpace& g, const std::string& resolved_toml,
                         const std::vector<std::pair<std::string, double>>& extra = {});

}  // namespace hinflow::control
