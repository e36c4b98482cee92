#include "hinflow/io/atomic.hpp"

#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "hinflow/io/error.hpp"

namespace fs = std::filesystem;

namespace hinflow::io {

std::string temporary_name(const std::string& path) {
  fs::path p(path);
  fs::path dir = p.parent_path();
  if (!dir.empty()) ensure_directory(dir.string());
  return (dir / ("." + p.filename().string() + ".tmp." + std::to_string(::getpid()))).string();
}

void commit_temporary(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InputError("cannot move output into place at '" + path + "': " + ec.message());
}

void write_text_atomic(const std::string& path, const std::string& text) {
  std::string tmp = temporary_name(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError("cannot write output file '" + path + "'");
    out << text;
    if (!out) throw InputError("cannot write output file '" + path + "'");
  }
  commit_temporary(tmp, path);
}

void ensure_directory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec && fs::is_directory(dir)) ec.clear();  // another process (an MPI rank) made a part of it meanwhile
  if (ec || !fs::is_directory(dir)) throw InputError("cannot create directory '" + dir + "'");
}

std::string utc_timestamp() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace hinflow::io
