/// \brief Text files written atomically: to PATH.tmp, then renamed over PATH, so a crash or a full
/// disk leaves the previous file intact. Throws lbm::Error naming the file.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "lbm/core/error.hpp"

namespace lbm {

inline void write_text_atomic(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) throw Error("cannot write " + tmp.string() + " (disk full or directory not writable?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}

}  // namespace lbm
