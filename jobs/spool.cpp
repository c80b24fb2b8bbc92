#include "jobs/spool.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <openssl/evp.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace coverit::jobs {

std::string sha256_hex(std::string_view bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &n, EVP_sha256(), nullptr) != 1) throw std::runtime_error("sha256: EVP_Digest failed");
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (unsigned i = 0; i < n; ++i) {
    s += hex[md[i] >> 4];
    s += hex[md[i] & 15];
  }
  return s;
}

bool is_safe_upload_name(const std::string& name) {
  if (name.empty() || name.size() > 255 || name == "." || name == ".." || name[0] == '.') return false;
  for (unsigned char c : name)
    if (c == '/' || c == '\\' || c < 0x20 || c == 0x7f) return false;
  return true;
}

namespace {
std::string sys_error(const std::string& what, const std::filesystem::path& p) {
  return what + " " + p.string() + ": " + std::strerror(errno);
}
}  // namespace

void write_file_durably(const std::filesystem::path& file, std::string_view bytes) {
  std::random_device rd;
  const auto tmp = file.parent_path() / ("." + file.filename().string() + ".tmp" + std::to_string(::getpid()) + "." + std::to_string(rd()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(sys_error("cannot create", tmp));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      const std::string e = sys_error("cannot write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(e);
    }
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0) {
    const std::string e = sys_error("cannot fsync", tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    throw std::runtime_error(e);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    const std::string e = sys_error("cannot rename onto", file);
    ::unlink(tmp.c_str());
    throw std::runtime_error(e);
  }
  const auto dir = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

Spool::Spool(std::filesystem::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create the spool folder " + dir_.string() + ": " + ec.message());
}

Artifact Spool::put(const std::string& name, std::string_view bytes) const {
  if (!is_safe_upload_name(name)) throw std::invalid_argument("artifact name '" + name + "' is not a plain file name");
  Artifact a;
  a.name = name;
  a.hash = sha256_hex(bytes);
  a.bytes = bytes.size();
  if (!has(a.hash)) write_file_durably(path_of(a.hash), bytes);
  return a;
}

std::filesystem::path Spool::path_of(const std::string& hash) const {
  if (hash.size() != 64) throw std::invalid_argument("artifact hash '" + hash + "' is not 64 hex digits");
  for (char c : hash)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) throw std::invalid_argument("artifact hash '" + hash + "' is not 64 hex digits");
  return dir_ / hash;
}

bool Spool::has(const std::string& hash) const {
  std::error_code ec;
  return std::filesystem::is_regular_file(path_of(hash), ec);
}

std::string Spool::read(const std::string& hash) const {
  std::ifstream in(path_of(hash), std::ios::binary);
  if (!in) throw std::runtime_error("artifact " + hash + " is not in the spool " + dir_.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace coverit::jobs
