// hinflow os — Orr–Sommerfeld eigenvalues of plane Poiseuille flow (paper eq. (32)).
//
//   hinflow os --re 10000 --omega 0.22 [--omega-imag WI] [--json]   spatial TS mode: alpha, growth per 2 pi
//   hinflow os --re 10000 --alpha 1 [--alpha-imag AI] [--json]      temporal least stable mode: omega, c
//   hinflow os --re 10000 --alpha-r 1 [--json]                      real omega with Re alpha_TS = alpha_r
//   hinflow os --re 10000 --neutral [--omega-min A --omega-max B]   neutral frequencies (Im alpha_TS = 0)
//   --spectrum (with --omega or --alpha) also lists every eigenvalue; --n N sets the Chebyshev order.
//   --config FILE / --set stability.re=... / --set stability.n=...: keys under [stability]
//   (--re and --n override them). Every user error: one line on stderr, exit status 2.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"
#include "hinflow/stability/schema.hpp"

namespace hinflow::app {
namespace {

using stability::cdouble;

struct OsArgs {
  std::string config;
  std::vector<std::string> sets;
  std::string re, n, omega, omega_imag, alpha, alpha_imag, alpha_r, omega_min, omega_max;
  bool neutral = false, spectrum = false, json = false;
};

// Parses the value of a numeric option; InputError names the option.
double number(const char* name, const std::string& text) {
  if (text.empty()) throw InputError(std::string(name) + ": needs a number");
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') throw InputError(std::string(name) + ": expected a number, got '" + text + "'");
  if (!std::isfinite(v)) throw InputError(std::string(name) + ": must be finite, got '" + text + "'");
  return v;
}

io::Json pair(cdouble z) { return io::Json::array({z.real(), z.imag()}); }

std::string complex_str(cdouble z) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.12f %c %.12fi", z.real(), z.imag() < 0 ? '-' : '+', std::abs(z.imag()));
  return buf;
}

int run_os(CLI::App& sub, const OsArgs& a) {
  if (!sub.remaining().empty()) throw InputError("os: unknown argument '" + sub.remaining().front() + "'");
  auto given = [&](const char* opt) { return sub.count(opt) > 0; };
  const int modes = given("--omega") + given("--alpha") + given("--alpha-r") + (a.neutral ? 1 : 0);
  if (modes != 1) throw InputError("os: give exactly one of --omega, --alpha, --alpha-r, --neutral");
  if (given("--omega-imag") && !given("--omega")) throw InputError("--omega-imag: needs --omega");
  if (given("--alpha-imag") && !given("--alpha")) throw InputError("--alpha-imag: needs --alpha");
  if ((given("--omega-min") || given("--omega-max")) && !a.neutral)
    throw InputError("--omega-min/--omega-max: only with --neutral");
  if (a.spectrum && !(given("--omega") || given("--alpha")))
    throw InputError("--spectrum: only with --omega or --alpha");

  io::Config cfg = load_config(a.config, a.sets);
  char buf[64];
  if (given("--re")) {
    std::snprintf(buf, sizeof buf, "stability.re=%.17g", number("--re", a.re));
    cfg.set(buf);
  }
  if (given("--n")) {
    const double nv = number("--n", a.n);
    if (nv != std::floor(nv)) throw InputError("--n: expected an integer, got '" + a.n + "'");
    std::snprintf(buf, sizeof buf, "stability.n=%d", static_cast<int>(nv));
    cfg.set(buf);
  }
  validate_config(cfg);
  const auto oc = stability::read_os_config(cfg);
  const double re = oc.re;
  const stability::OrrSommerfeldOptions opt = oc.options;
  const stability::OrrSommerfeld os(re, opt);

  io::Json j;
  j["command"] = "os";
  j["re"] = re;
  j["n"] = opt.n;
  std::vector<cdouble> spectrum;
  std::string title;
  std::vector<std::pair<std::string, std::string>> rows;
  if (given("--omega") || given("--alpha-r")) {
    stability::OsMode m;
    if (given("--omega")) {
      const cdouble w(number("--omega", a.omega), given("--omega-imag") ? number("--omega-imag", a.omega_imag) : 0.0);
      m = os.spatial_mode(w);
      title = "spatial Tollmien-Schlichting mode at omega = " + complex_str(w);
      if (a.spectrum) spectrum = os.spatial_spectrum(w);
    } else {
      m = os.spatial_mode_for_alpha_r(number("--alpha-r", a.alpha_r));
      title = "spatial Tollmien-Schlichting mode with Re alpha = " + a.alpha_r;
    }
    j["problem"] = "spatial";
    j["omega"] = pair(m.omega);
    j["alpha"] = pair(m.alpha);
    j["c"] = pair(m.omega / m.alpha);
    j["growth_per_2pi"] = m.growth_per_2pi();
    j["wavelength"] = 2 * M_PI / m.alpha.real();
    rows = {{"omega", complex_str(m.omega)},
            {"alpha", complex_str(m.alpha)},
            {"c = omega/alpha", complex_str(m.omega / m.alpha)},
            {"growth per 2 pi", (std::snprintf(buf, sizeof buf, "%.8f", m.growth_per_2pi()), buf)}};
    if (a.spectrum) j["spatial_spectrum"] = io::Json::array();
    for (cdouble z : spectrum) j["spatial_spectrum"].push_back(pair(z));
  } else if (given("--alpha")) {
    const cdouble al(number("--alpha", a.alpha), given("--alpha-imag") ? number("--alpha-imag", a.alpha_imag) : 0.0);
    if (al == 0.0) throw InputError("--alpha: must be nonzero (c = omega/alpha)");
    const stability::OsMode m = os.temporal_mode(al);
    title = "temporal least stable mode at alpha = " + complex_str(al);
    j["problem"] = "temporal";
    j["alpha"] = pair(m.alpha);
    j["omega"] = pair(m.omega);
    j["c"] = pair(m.omega / m.alpha);
    j["growth_rate"] = m.omega.imag();
    rows = {{"alpha", complex_str(m.alpha)},
            {"omega", complex_str(m.omega)},
            {"c = omega/alpha", complex_str(m.omega / m.alpha)}};
    if (a.spectrum) {
      spectrum = os.temporal_spectrum(al);
      j["temporal_spectrum"] = io::Json::array();
      for (cdouble z : spectrum) j["temporal_spectrum"].push_back(pair(z));
    }
  } else {
    const double lo = given("--omega-min") ? number("--omega-min", a.omega_min) : 0.05;
    const double hi = given("--omega-max") ? number("--omega-max", a.omega_max) : 0.6;
    const auto nf = os.neutral_frequencies(lo, hi);
    std::snprintf(buf, sizeof buf, "[%g, %g]", lo, hi);
    title = std::string("neutral frequencies of the TS mode in ") + buf;
    j["problem"] = "neutral";
    j["omega_min"] = lo;
    j["omega_max"] = hi;
    j["neutral_frequencies"] = nf;
    for (double w : nf) {
      std::snprintf(buf, sizeof buf, "%.10f", w);
      rows.push_back({"omega", buf});
    }
    if (nf.empty()) rows.push_back({"(none)", "the TS mode is stable in this range"});
  }
  io::add_provenance(j, cfg.resolved_toml());
  if (a.json) {
    print_json(j);
    return 0;
  }
  std::printf("Orr-Sommerfeld, plane Poiseuille flow, Re = %g, n = %d\n%s\n", re, opt.n, title.c_str());
  for (const auto& [k, v] : rows) std::printf("  %-16s %s\n", k.c_str(), v.c_str());
  if (!spectrum.empty()) {
    std::printf("  all %zu eigenvalues (%s):\n", spectrum.size(), given("--alpha") ? "omega" : "alpha");
    for (cdouble z : spectrum) std::printf("    %s\n", complex_str(z).c_str());
  }
  return 0;
}

Register reg("os", "Orr-Sommerfeld eigenvalues of plane Poiseuille flow (temporal, spatial, neutral)", [](CLI::App& sub) {
  auto a = std::make_shared<OsArgs>();
  sub.allow_extras();
  sub.add_option("--config", a->config, "TOML configuration file (keys under [stability]: re, n)");
  sub.add_option("--set", a->sets, "override a configuration key, e.g. --set stability.n=120");
  sub.add_option("--re", a->re, "Reynolds number (overrides stability.re; default 10000)")->expected(0, 1);
  sub.add_option("--n", a->n, "Chebyshev order (overrides stability.n; default 100)")->expected(0, 1);
  sub.add_option("--omega", a->omega, "frequency: spatial TS mode")->expected(0, 1);
  sub.add_option("--omega-imag", a->omega_imag, "imaginary part of a complex frequency")->expected(0, 1);
  sub.add_option("--alpha", a->alpha, "wavenumber: temporal least stable mode")->expected(0, 1);
  sub.add_option("--alpha-imag", a->alpha_imag, "imaginary part of a complex wavenumber")->expected(0, 1);
  sub.add_option("--alpha-r", a->alpha_r, "real omega whose TS mode has Re alpha = alpha_r")->expected(0, 1);
  sub.add_flag("--neutral", a->neutral, "neutral frequencies of the TS mode");
  sub.add_option("--omega-min", a->omega_min, "lower end of the --neutral scan (default 0.05)")->expected(0, 1);
  sub.add_option("--omega-max", a->omega_max, "upper end of the --neutral scan (default 0.6)")->expected(0, 1);
  sub.add_flag("--spectrum", a->spectrum, "also list every eigenvalue");
  sub.add_flag("--json", a->json, "machine-readable output");
  describe_keys(sub, {"stability"});
  return [a, &sub]() { return run_os(sub, *a); };
});

}  // namespace
}  // namespace hinflow::app
