#pragma once
// The HTTP/JSON API of coveritd on 127.0.0.1 (docs/daemon.md lists the routes). Every
// request but GET /api/v1/health needs the token ("Authorization: Bearer TOKEN"), else
// 401. Errors are JSON {"error": {"code", "message"}}; a rejected request changes nothing.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "jobs/api_projects.hpp"
#include "jobs/controller.hpp"
#include "jobs/spool.hpp"
#include "jobs/store.hpp"

namespace httplib {
class Server;
}

namespace coverit::jobs {

struct ApiOptions {
  std::string bind = "127.0.0.1";             ///< listen address
  int port = 8787;                            ///< TCP port (0: any free port, see ApiServer::port())
  std::size_t max_body_bytes = 64u << 20;     ///< larger request bodies get 413, bytes
  std::string token;                          ///< required on every request but health; non-empty
  std::chrono::milliseconds sse_poll{200};    ///< the event stream looks for new events this often (ms)
  ProjectsOptions projects;                   ///< the projects API and web UI (jobs/api_projects.hpp); root empty: off
};

/// The token of a data folder: read from DIR/token, or made (32 random bytes, hex) and
/// written with mode 0600 on first start. Throws std::runtime_error naming the file when
/// it cannot, or when the file is readable by others.
std::string load_or_make_token(const std::filesystem::path& data_dir);

/// Compares two strings in time that depends only on their lengths, never on where they
/// first differ (no early exit): the API token check uses it so that the reply time
/// tells an attacker nothing about how much of a guessed token is right.
bool constant_time_equal(std::string_view a, std::string_view b);

/// Decodes standard base64 (padding optional); false on a bad character.
bool decode_base64(const std::string& in, std::string& out);

class ApiServer {
public:
  ApiServer(Controller& controller, Store& store, const Spool& spool, ApiOptions options);
  ~ApiServer();
  ApiServer(const ApiServer&) = delete;
  ApiServer& operator=(const ApiServer&) = delete;

  /// Binds the socket; returns the port. Throws std::runtime_error when it cannot.
  int bind();
  /// Serves until stop() (blocks).
  void serve();
  void stop();
  int port() const { return port_; }

private:
  void routes();
  Controller& controller_;
  Store& store_;
  const Spool& spool_;
  ApiOptions options_;
  std::unique_ptr<httplib::Server> http_;
  std::unique_ptr<ProjectsApi> projects_;
  std::mutex serve_mu_;  // orders serve() against stop()
  std::atomic<bool> stopping_{false};
  bool serving_ = false;
  int port_ = 0;
};

}  // namespace coverit::jobs
