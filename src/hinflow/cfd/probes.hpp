#pragma once
// hinflow::cfd — what a run measures at its sensors and probes, and the reduction against an
// uncontrolled reference run: the nonlinear side of the one measure the design predicts
// (design.json "closed_loop_analysis.probes", design/stages.hpp ProbeReduction).
//
// Every entry of cfd.sensors.x is recorded; the controller reads those in cfd.control.sensor_order
// (fed back), the others are probes only. Over the last quarter of the recorded series each
// sensor's shear gets
//   - its rms (summary.json "sensor_rms_last_quarter");
//   - the amplitude |A_f| at every forcing frequency omega_f (the inlet modes' omega, the
//     disturbing pair's), fitted by least squares to y(t) = c + sum_f Re(A_f e^{i omega_f t})
//     ("forcing_omega", "sensor_amplitude_last_quarter"). The fit separates frequencies closer
//     than a DFT of the window could (the packet's modes are 0.02 apart, the window of the
//     shortened runs is 150 long: 2 pi / 150 = 0.04).
// The measured reduction at a sensor is reference / run, of the rms and per forcing omega: the
// quantity the design's |Zu| / |Zc| predicts at the same x and omega.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/io/json.hpp"

namespace hinflow::cfd {

/// |A_f| of each series over samples [from, t.size()): y holds the samples row by row (ns per
/// sample). Returns ns x omega.size(). Needs more samples than 2 omega.size() + 1.
Eigen::MatrixXd forced_amplitudes(const std::vector<double>& t, const std::vector<double>& y, int ns,
                                  const std::vector<double>& omega, std::size_t from);

struct MeasuredReduction {
  std::vector<double> x;                   ///< sensors both runs have
  std::vector<bool> fed_back;              ///< in the controlled run
  std::vector<double> rms;                 ///< rms reference / rms run
  std::vector<double> omega;               ///< forcing frequencies
  std::vector<std::vector<double>> per_omega;  ///< [sensor][omega]: |A| reference / |A| run
  io::Json json() const;
};

/// From two summary.json objects (the reference: uncontrolled). InputError naming `what` when
/// their forcing frequencies differ or they share no sensor position.
MeasuredReduction measured_reduction(const io::Json& reference, const io::Json& run, const std::string& what);

}  // namespace hinflow::cfd
