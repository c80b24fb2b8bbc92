#pragma once
// The artifact spool: every uploaded input and every output of a job is one file in the
// spool folder named by the SHA-256 of its bytes (so the same bytes are stored once), and
// written atomically (temporary file, fsync, rename, fsync of the folder): after a crash
// a spool file is either whole or absent.
#include <filesystem>
#include <string>
#include <string_view>

#include "jobs/job.hpp"

namespace coverit::jobs {

/// SHA-256 of the bytes, 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

/// True for a plain file name a client may give an upload: 1..255 bytes, none of '/',
/// '\\', NUL or control characters, not "." or "..", not starting with '.'.
bool is_safe_upload_name(const std::string& name);

/// Writes the file atomically (tmp + fsync + rename + fsync of the folder). Throws
/// std::runtime_error naming the file on failure.
void write_file_durably(const std::filesystem::path& file, std::string_view bytes);

class Spool {
public:
  /// Creates the folder if needed. Throws std::runtime_error naming it when it cannot.
  explicit Spool(std::filesystem::path dir);
  /// Stores the bytes under their hash (once); the artifact records `name`, which must be
  /// safe (is_safe_upload_name) or std::invalid_argument is thrown.
  Artifact put(const std::string& name, std::string_view bytes) const;
  /// The file of a hash; throws std::invalid_argument for anything but 64 hex digits.
  std::filesystem::path path_of(const std::string& hash) const;
  bool has(const std::string& hash) const;
  /// The bytes of a stored artifact; throws std::runtime_error when absent.
  std::string read(const std::string& hash) const;
  const std::filesystem::path& dir() const { return dir_; }

private:
  std::filesystem::path dir_;
};

}  // namespace coverit::jobs
