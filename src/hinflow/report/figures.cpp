#include "hinflow/report/figures.hpp"

#include <vector>

namespace hinflow::report {
namespace {

struct Known {
  const char* file;
  const char* what;  // what is plotted
  const char* look;  // what to look for
};

// In the order of the page (the paper's figure numbers), one entry per file a plotting script writes.
const std::vector<Known>& known() {
  static const std::vector<Known> k{
      // plot_freqresp.py
      {"fig3_magnitude_map.png",
       "Fig. 3 of the paper: log10 |G_uz(jω, x − x0)|, the linear model's wall-shear response to the actuator "
       "panels, over the frequency ω (0.05 to 1) and the distance x − x0 from the panels (white dashed lines: "
       "panel edges; the colours span the top 8 decades).",
       "the band ω ≈ 0.17–0.27 where the magnitude keeps rising with the distance downstream (the "
       "Tollmien–Schlichting waves); higher frequencies die out within a few π of the panels, lower ones decay "
       "slowly."},
      {"fig4_bode.png",
       "Fig. 4: Bode plots of G_uz(jω, x − x0), magnitude (top) and unwrapped phase (bottom), at x = x0 + 10π, "
       "20π and 40π downstream of the panels.",
       "the magnitude peak inside the growth band rising from one point to the next, and the phase falling "
       "ever faster with the distance (a travelling wave: the delay the controller has to live with)."},
      {"fig5_along_x.png",
       "Fig. 5: magnitude (top, log axis) and phase (bottom) of G_uz along x at ω = 0.22 (solid: the linear "
       "model, freqresp_w022.h5), against the spatial Orr–Sommerfeld eigenvalue of os_w022.json (dashed: "
       "e^(−α_i x) and −α_r x, drawn through the model's value at x − x0 = 60π).",
       "the solid curves parallel to the dashed ones away from the panels: the model's growth and wavenumber "
       "are those of the Orr–Sommerfeld mode (the numbers are in the table of the paper's values)."},
      // plot_design.py
      {"fig6_disturbance_model.png",
       "Fig. 6: the disturbance model F_2π(jω, x) = G(x + 2π)/G(x), the change of the response over 2π of "
       "channel, from the frequency data (solid) and its rational fit (dashed), magnitude in dB and phase; "
       "grey: the fitting range.",
       "the fit lying on the data across the grey band; |F_2π| above 0 dB marks the frequencies that grow "
       "downstream."},
      {"fit_rows.png",
       "Quality of the rational fits: |G_uz| of each sensor row (one panel per row), data solid and fit dashed, "
       "one colour per panel pair; each title gives the row's order and relative error in [0.03, 0.4] "
       "(shaded).",
       "the dashed curves on the solid ones throughout the shaded band (the errors are listed in the design "
       "section)."},
      {"fig8_weights.png",
       "Fig. 8: magnitudes of the frequency-dependent weights of the generalised plant (Fig. 7): w2, the "
       "band-pass shape of the weight on the sensors' shear; w3 = 5.12·10⁵ W4⁻³, the band-stop shape of the "
       "control penalty; W4, the band-pass shape of the upstream disturbance.",
       "w2 and W4 peaking in the growth band where w3 dips: control is cheap where the waves grow and "
       "expensive elsewhere (the shapes move with the configuration's growth band)."},
      {"fig9_closed_loop_map.png",
       "Fig. 9: log10 of the shear response |z| along the channel over frequency, without control (top) and "
       "with the full-order controller (bottom); white dotted lines: sensors; x from x0 of the first pair.",
       "the ridge of the growth band, rising downstream in the top panel, cut down where the sensors and panel "
       "pairs are in the bottom one."},
      {"fig10_along_x.png",
       "Fig. 10: at ω ≈ 0.22, the shear magnitude along x with control (solid) and without (dashed), the "
       "control effort |u_j| × 10⁴ at the centres of the panel pairs (circles) and the sensors (triangles).",
       "the controlled shear falling far below the uncontrolled one downstream of the actuators, and the size "
       "of the control effort that it takes."},
      {"fig11_downstream.png",
       "Fig. 11: the shear magnitude at the downstream evaluation point against frequency, uncontrolled "
       "(dashed) and controlled (solid); the title gives the reduction factor at ω = 0.22.",
       "the gap between the curves across the growth band (the reduction factor of the design section), and "
       "no amplification at other frequencies."},
      {"reynolds_reduction.png",
       "The controller designed at the nominal Reynolds number (grey line), analysed with the linear model at "
       "the other Reynolds numbers of design.json \"reynolds_robustness\": the downstream reduction at "
       "ω = 0.22 (circles) and its minimum over that Reynolds number's growth band (squares); red crosses: "
       "stability not certified there.",
       "how fast the reduction falls away from the design point, and where the certificate ends (the table of "
       "the design section)."},
      // plot_cfd.py
      {"wall_shear.png",
       "Nonlinear solver: the lower-wall shear perturbation (black) and the wall transpiration × Re/24 (red) "
       "along the physical channel (x < L, the fringe left out) at the last stored time; grey vertical lines: "
       "sensors.",
       "without control, the wave growing downstream; with control, the shear after the actuators well below "
       "the dashed uncontrolled curve, and transpiration only over the panels."},
      {"sensors.png",
       "Nonlinear solver: the wall shear at each sensor against time (top) and its rms over a sliding window "
       "of one period 2π/0.22 on a log axis (bottom), one colour per sensor.",
       "the rms curves levelling off once the start-up transient has passed; with control, their level "
       "against the dashed uncontrolled one is the reduction factor of the closed-loop table (rms over the "
       "last quarter of the run)."},
      // plot_downstream.py
      {"downstream_reduction.png",
       "Prediction against measurement: the reduction factor uncontrolled / controlled of the wall shear against ω at "
       "every sensor and probe of the design (one panel each, x − x0 from the first pair), the design's linear "
       "prediction |Zu|/|Zc| (line) and the nonlinear runs with the full-order controller at the design's Re "
       "(markers: amplitude at each forcing ω over the last quarter); the growth band shaded, dotted: no reduction.",
       "the markers on the line where the linear model holds, and the worst point of the line inside the shaded "
       "band, which is what an arbitrary TS content in the band gets."},
      {"downstream_wall_shear.png",
       "The wall shear perturbation along x at the last stored time, uncontrolled (grey) and controlled (blue), on a "
       "log axis: thin, the shear itself; thick, its envelope (maximum over one TS wavelength 2π); vertical lines: "
       "the fed-back sensors (solid) and the probes (dashed).",
       "the controlled envelope dropping past the actuators and then growing again at the TS rate, parallel to the "
       "uncontrolled one: the gap between the two is the reduction downstream."},
      // plot_study.py
      {"study_gamma.png",
       "Design study: the verified γ of every grid point against each grid parameter (one panel per grid "
       "axis, one line per setting of the other axes; filled circles: robust stability guaranteed, open: no "
       "guarantee; triangles: reduced controllers of the primary method, stars: the smallest order with "
       "γ < 1); dotted: γ = 1.",
       "the settings that keep γ below 1, and how much the reduced controllers lose against the full order."},
      {"study_reduction.png",
       "Design study: the downstream shear reduction at ω = 0.22 of each point's full-order design (linear "
       "analysis, circles) and, where the nonlinear check ran, in the nonlinear solver (squares, dashed), on "
       "a log axis.",
       "whether the nonlinear reduction follows the linear one across the grid."},
      {"study_band.png",
       "Design study: the downstream shear reduction over the growth band at the most downstream probe of each "
       "point's analysis (linear, full order): the worst value in the band (circles) and the band-integrated "
       "reduction of a flat-spectrum input (squares, dashed), on a log axis.",
       "which settings raise the worst case in the band, and what they cost in the integrated reduction."},
  };
  return k;
}

}  // namespace

std::string figure_caption(const std::string& file_name, const std::string& context) {
  const std::string ctx = context.empty() ? std::string() : " " + context;
  for (const auto& k : known())
    if (file_name == k.file) return k.what + ctx + " **Look for:** " + k.look;
  return "A figure of this folder that the report does not draw itself; its title and axes say what it shows." + ctx;
}

int figure_rank(const std::string& file_name) {
  const auto& k = known();
  for (std::size_t i = 0; i < k.size(); ++i)
    if (file_name == k[i].file) return static_cast<int>(i);
  return static_cast<int>(k.size());
}

}  // namespace hinflow::report
