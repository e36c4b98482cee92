#pragma once
// hinflow::channel — frequency responses G_uz(jω, x − x0) of the long non-periodic channel.
//
// Purpose
//   From the linear model of model.hpp (Section II-A, eqs. (4)–(12), (18)–(20)) and a
//   list of frequencies, computes the transfer function from the pump input u to the
//   lower-wall shear perturbation z at sample points x (eqs. (7), (12)), including the
//   pump dynamics q = Cp Bp/(s − Ap) u.
// Methods (one interface, FreqRespMethod)
//   Star   — the paper's chain of Redheffer star products of 5-point segments
//            (eqs. (13)–(17)), with repeated doubling over identical segments;
//   Direct — one block-banded LU solve of the whole finite channel per frequency (reference);
//   Fast   — the discrete spatial modes of the constant-coefficient 5-point recurrence:
//            the channel's Green's function in modal form, O(1) per output point.
//            Exact for an infinitely long channel; differs from Direct only by the
//            reflections from the far ends (shown in the tests to shrink with padding).
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, Section II-A.
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/channel/model.hpp"
#include "hinflow/io/config.hpp"

namespace hinflow::channel {

enum class FreqRespMethod { Fast, Star, Direct };
FreqRespMethod parse_method(const std::string& name);  // InputError on unknown names
std::string method_name(FreqRespMethod m);

struct FrequencyResponseData {
  std::vector<double> omega;  ///< K frequencies (rad per unit time)
  std::vector<double> x;      ///< P sample points, relative to x0 (x_abs − x0)
  Eigen::MatrixXcd G;         ///< K × P: G(k, p) = G_uz(jω_k, x_p)
};

struct FreqRespOptions {
  FreqRespMethod method = FreqRespMethod::Fast;
  int threads = 0;        ///< 0: all cores (OpenMP)
  bool progress = true;   ///< progress bar with ETA on stderr
};

/// Responses at the model's sample points (ChannelGeometry::sample_points()).
FrequencyResponseData frequency_response(const ChannelModel& model, const std::vector<double>& omega,
                                         const FreqRespOptions& opt = {});

/// The paper's 320 unevenly spaced frequencies, 240 of them in [0.1, 1] (Section II-B).
std::vector<double> paper_frequencies();

}  // namespace hinflow::channel

namespace hinflow::channel {
/// Reads [freqresp]: `omega` (array, or absent for the paper's 320 points), `method`, `threads`.
struct FreqRespJob {
  std::vector<double> omega;
  FreqRespOptions options;
};
FreqRespJob read_freqresp_job(io::Config& cfg);

/// HDF5 layout: datasets omega (K), x (P, relative to x0), G_uz (K x P complex {r, i});
/// attributes x0, method, re, and the provenance of io::write_provenance.
void write_frequency_response(const std::string& path, const FrequencyResponseData& data, const ChannelModel& model,
                              FreqRespMethod method, const std::string& resolved_toml);
FrequencyResponseData read_frequency_response(const std::string& path);

/// Spatial growth and wavenumber of a response along x: least-squares slopes of ln|G| and of
/// the unwrapped phase over x in [a, b] (Figs. 5–6; the TS mode far downstream).
struct DownstreamFit {
  double growth_per_2pi = 0;  ///< |G(x + 2 pi)| / |G(x)|
  double alpha_r = 0;         ///< minus the phase slope (responses exp(+j omega t))
};
DownstreamFit fit_downstream(const std::vector<double>& x, const std::vector<std::complex<double>>& g, double a,
                             double b);
}  // namespace hinflow::channel
