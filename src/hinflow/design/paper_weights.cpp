// The printed weights of Section III-A tested on our data in several readings of their units
// (design.hpp: paper_weights_check). The printed text is garbled in places (w2's gain "2.8 10^4",
// five numbers for Q2), and the paper does not say in which units its shear and input are
// measured; the normalised coprime factorisation is not scale invariant, so Theorem 1 on the
// printed weights depends on that reading. Readings tried:
//   shear:  du/dy (the velocity gradient of eq. (7))  or  tau_w = (1/Re) du/dy (the wall stress
//           in units of rho U0^2);
//   w2 gain: 2.8e4 as printed, 2.8 (exponent lost) or 2.8e-4 (sign of the exponent lost);
//   input:  u, the pump input of eqs. (18)-(19) ("G_uz from the pump input u"), or q, the pump
//           output (the transpiration amplitude): G_q = G_u / (Cp Bp / (s - Ap)).
#include <cmath>

#include "hinflow/control/hinf.hpp"
#include "hinflow/design/design.hpp"

namespace hinflow::design {
namespace {

using control::StateSpace;
using Eigen::MatrixXd;

const std::vector<double> kQ1 = {2.2e-3, 3.1e-3, 3.2e-3, 2.4e-3};
const std::vector<double> kQ2 = {2.4, 2.4, 2.0, 3.27};  // printed "2.4, 2, .4, 2, 3.27": five numbers for four
const std::vector<double> kQ3 = {1.95, 2.5, 1.72, 1.44};

}  // namespace

PaperWeightsCheck paper_weights_check(const ChannelData& data, const RowFits& fits, const DisturbanceModel& d,
                                      const DesignParameters& p, double re, bool synthesise) {
  PaperWeightsCheck out;
  out.applicable = p.sensors == 4 && p.pairs == 4;
  if (!out.applicable) return out;
  double best_ratio = 1e300;
  for (const char* input : {"u", "q"}) {
    // data in the reading's input units; the fit of the rows in those units
    control::FrequencyResponse g = data.G;
    if (std::string(input) == "q")
      for (std::size_t i = 0; i < g.omega.size(); ++i) g.data[i] /= data.pair.pump.transfer({0.0, g.omega[i]});
    DesignParameters pf = p;
    pf.row_orders = fits.orders;
    pf.warm_start_poles.clear();
    for (const char* shear : {"du/dy", "tau = du/dy / Re"}) {
      const double s = std::string(shear) == "du/dy" ? 1.0 : re;
      control::FrequencyResponse gs = g;
      for (auto& m : gs.data) m /= s;
      const RowFits f = fit_rows(gs, pf);
      const auto lcf = control::normalized_lcf(f.fit.model);
      for (double w2gain : {2.8e4, 2.8, 2.8e-4}) {
        std::vector<StateSpace> w1;
        for (double q : kQ1) w1.push_back(StateSpace::gain(MatrixXd::Constant(1, 1, q)));
        const auto ud = control::evaluate_uncertainty_data(gs, lcf, w1, diagonal_weight(weight_w2(w2gain), kQ2),
                                                           diagonal_weight(weight_w3(), kQ3));
        const auto v = control::validate_consistency(ud);
        PaperReading r;
        r.input = input;
        r.shear = shear;
        r.w2_gain = w2gain;
        r.worst_norm_ratio = v.worst_norm_ratio;
        r.worst_omega = v.worst_index >= 0 ? ud.omega[static_cast<std::size_t>(v.worst_index)] : 0.0;
        r.passes_theorem_1 = v.all_consistent;
        if (v.all_consistent && synthesise) {
          // the printed design: W4, W5 = 20 sqrt 2, W6 = 20, rho = 1, unshifted printed shapes
          UncertaintyModel u;
          u.lcf = lcf;
          u.q1 = kQ1;
          u.q2 = kQ2;
          u.q3 = kQ3;
          Weights w;
          w.w2 = weight_w2(w2gain);
          w.w3 = weight_w3();
          w.W4 = weight_W4();
          w.centre = d.band_centre;
          DesignParameters pp = p;
          pp.w5 = 20 * std::sqrt(2.0);
          pp.w6 = 20.0;
          r.synthesised = true;
          try {
            const auto plant = generalized_plant(plant_blocks(f.fit.model, u, d, w, pp, 1.0));
            control::HinfOptions ho;
            ho.gamma_max = 1e14;  // the printed levels can make the problem very badly scaled
            ho.gamma_tolerance = 1e-3;
            r.gamma = control::hinf_synthesis(plant, 5, 4, ho).gamma;
          } catch (const std::exception& e) {
            r.synthesis_error = e.what();
          }
        }
        if (v.worst_norm_ratio < best_ratio) best_ratio = v.worst_norm_ratio, out.closest = static_cast<int>(out.readings.size());
        out.readings.push_back(std::move(r));
      }
    }
  }
  out.any_passes = best_ratio <= 1.0;
  return out;
}

}  // namespace hinflow::design
