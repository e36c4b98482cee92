#pragma once
// hinflow::io — write-then-rename helpers, so that no reader sees a half-written output.
#include <string>

namespace hinflow::io {
/// "dir/.name.tmp.<pid>" next to path.
std::string temporary_name(const std::string& path);
/// Renames tmp onto path (same directory, atomic on POSIX). Creates the directory if needed.
void commit_temporary(const std::string& tmp, const std::string& path);
/// Writes text atomically.
void write_text_atomic(const std::string& path, const std::string& text);
/// Creates a directory (and parents); InputError naming it on failure.
void ensure_directory(const std::string& dir);
/// "2026-12-12T09:51:41Z"
std::string utc_timestamp();
}  // namespace hinflow::io
