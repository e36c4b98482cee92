#include "schema.hpp"

#include "hinflow/cfd/schema.hpp"
#include "hinflow/channel/schema.hpp"
#include "hinflow/design/schema.hpp"
#include "hinflow/stability/schema.hpp"
#include "hinflow/study/schema.hpp"

namespace hinflow::app {

const io::Schema& config_schema() {
  static const io::Schema schema = [] {
    io::Schema s;
    s.add(stability::config_section());
    s.add(channel::model_section());
    s.add(channel::freqresp_section());
    s.add(design::config_section());
    s.add(design::cascade_section());
    s.add(cfd::config_section());
    s.add(study::config_section());
    return s;
  }();
  return schema;
}

void validate_config(const io::Config& cfg) { config_schema().validate(cfg); }

}  // namespace hinflow::app
