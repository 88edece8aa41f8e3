/// \brief Every output file is written atomically: its bytes go to PATH.tmp, which is flushed to
/// the disk (fsync) and then renamed over PATH. A crash, a kill or a full disk leaves the previous
/// PATH intact and readable; on failure the temporary is removed and a WriteError names the file
/// and the system's reason (e.g. "No space left on device").
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "lbm/core/error.hpp"

namespace lbm {

/// An output file that could not be written (a full disk, a directory that is not writable):
/// the run stops, keeping its last good checkpoint (run/run_loop.hpp).
class WriteError : public Error {
 public:
  using Error::Error;
};

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

}  // namespace lbm
