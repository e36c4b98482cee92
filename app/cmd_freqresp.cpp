// hinflow freqresp CONFIG.toml [--set key=value]... [--method fast|star|direct] [--omega W1,W2,...] --out FILE.h5
//
// Frequency responses G_uz(j omega, x - x0) of the non-periodic channel (Section II-A).
#include <chrono>
#include <sstream>

#include "command.hpp"
#include "hinflow/channel/freqresp.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::app {
namespace {

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError("--omega: '" + item + "' is not a number");
    }
  }
  if (out.empty()) throw InputError("--omega: the frequency list is empty");
  return out;
}

struct Args {
  std::string config, out, method, omega;
  std::vector<std::string> sets;
  bool json = false;
};

Register reg("freqresp", "frequency responses G_uz(jw, x - x0) of the channel (Section II-A)", [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("config", a->config, "TOML configuration ([channel], [freqresp]; see examples/paper.toml)");
  sub.add_option("--set", a->sets, "override a configuration key, e.g. --set channel.re=5000")->type_name("KEY=VALUE");
  sub.add_option("--method", a->method, "fast (default), star (the paper's Redheffer star products) or direct");
  sub.add_option("--omega", a->omega, "comma-separated frequencies, replacing freqresp.omega");
  sub.add_option("--out", a->out, "output HDF5 file")->required();
  sub.add_flag("--json", a->json, "print a JSON summary");
  describe_keys(sub, {"channel", "freqresp"});
  return [a]() {
    io::Config cfg = load_config(a->config, a->sets);
    if (!a->method.empty()) cfg.set("freqresp.method=\"" + a->method + "\"");
    if (!a->omega.empty()) {
      auto w = parse_list(a->omega);
      std::string arr = "freqresp.omega=[";
      for (std::size_t i = 0; i < w.size(); ++i) arr += (i ? "," : "") + io::Json(w[i]).dump();
      cfg.set(arr + "]");
    }
    validate_config(cfg);
    auto params = channel::read_model_parameters(cfg);
    auto job = channel::read_freqresp_job(cfg);
    channel::ChannelModel model(params);
    auto t0 = std::chrono::steady_clock::now();
    auto data = channel::frequency_response(model, job.omega, job.options);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    channel::write_frequency_response(a->out, data, model, job.options.method, cfg.resolved_toml());
    if (a->json) {
      io::Json j;
      j["out"] = a->out;
      j["method"] = channel::method_name(job.options.method);
      j["frequencies"] = data.omega.size();
      j["samples"] = data.x.size();
      j["grid_points"] = model.grid().points;
      j["seconds"] = secs;
      io::add_provenance(j);
      print_json(j);
    } else {
      std::printf("wrote %s: %zu frequencies x %zu points (%s, %.2f s)\n", a->out.c_str(), data.omega.size(),
                  data.x.size(), channel::method_name(job.options.method).c_str(), secs);
    }
    return 0;
  };
});

}  // namespace
}  // namespace hinflow::app
