#include "schema.hpp"

#include "hinflow/cfd/schema.hpp"
#include "hinflow/channel/schema.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/stability/schema.hpp"

namespace hinflow::app {

const io::Schema& config_schema() {
  static const io::Schema schema = [] {
    io::Schema s;
    s.add(stability::config_section());
    s.add(channel::model_section());
    s.add(channel::freqresp_section());
    // Until the design stage declares its keys (src/hinflow/design/schema.cpp), its reader
    // checks them: types and values as it reads, and any key of [design] it does not read is
    // rejected as unknown.
    s.add(io::Section::reader_checked("design", "robust H-infinity design, Sections II-B to III-B (hinflow design)",
                                      [](io::Config& c) { design::read_design_parameters(c); }));
    s.add(cfd::config_section());
    return s;
  }();
  return schema;
}

void validate_config(const io::Config& cfg) { config_schema().validate(cfg); }

}  // namespace hinflow::app
