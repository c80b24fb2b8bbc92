#include "fuzz/api_harness.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <thread>

#include "fuzz/entry_points.hpp"
#include "jobs/api_server.hpp"
#include "jobs/controller.hpp"
#include "jobs/spool.hpp"
#include "jobs/store.hpp"

namespace coverit::fuzz {

namespace fs = std::filesystem;

namespace {

fs::path scratch_root() {
  std::error_code ec;
  const fs::path shm = "/dev/shm";
  const fs::path base = fs::is_directory(shm, ec) && ::access(shm.c_str(), W_OK) == 0 ? shm : fs::temp_directory_path();
  static int serial = 0;
  return base / ("coverit-fuzz-api-" + std::to_string(::getpid()) + "-" + std::to_string(serial++));
}

bool is_framing_header(std::string_view line) {
  const std::size_t colon = line.find(':');
  if (colon == std::string_view::npos) return false;
  std::string name(line.substr(0, colon));
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
  return name == "content-length" || name == "transfer-encoding" || name == "connection" || name == "expect";
}

}  // namespace

// METHOD SP /TARGET SP HTTP/1.x, a method httplib knows, the target without spaces or control bytes: what
// httplib needs to answer at all (it waits for more on a malformed request line, as it
// may: that is httplib's parser, not the API's request handling).
bool is_request_line(std::string_view line) {
  const std::size_t a = line.find(' ');
  const std::size_t b = a == std::string_view::npos ? a : line.find(' ', a + 1);
  if (a == 0 || b == std::string_view::npos || b == a + 1) return false;
  // httplib 0.11 neither answers nor closes on a method it does not know (it holds the
  // connection until its read timeout): the methods it knows only.
  static const std::string_view methods[] = {"GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS", "PATCH"};
  if (std::find(std::begin(methods), std::end(methods), line.substr(0, a)) == std::end(methods)) return false;
  const std::string_view target = line.substr(a + 1, b - a - 1);
  if (target[0] != '/') return false;
  // Nor on a target with a second '?' (its request-line pattern fails): one query at most.
  if (std::count(target.begin(), target.end(), '?') > 1) return false;
  for (char c : target)
    if (static_cast<unsigned char>(c) <= ' ' || static_cast<unsigned char>(c) >= 0x7f) return false;
  const std::string_view version = line.substr(b + 1);
  return version == "HTTP/1.1" || version == "HTTP/1.0";
}

std::optional<std::string> frame_request(std::string_view raw) {
  const std::size_t end = raw.find("\r\n\r\n");
  const std::string_view head = end == std::string_view::npos ? raw : raw.substr(0, end);
  const std::string_view body = end == std::string_view::npos ? std::string_view() : raw.substr(end + 4);
  std::string out;
  std::size_t at = 0;
  for (bool first = true; at <= head.size(); first = false) {
    std::size_t nl = head.find("\r\n", at);
    if (nl == std::string_view::npos) nl = head.size();
    const std::string_view line = head.substr(at, nl - at);
    if (first && !is_request_line(line)) return std::nullopt;
    bool header = line.find(':') != std::string_view::npos && line[0] != ' ' && line[0] != '\t';
    for (char c : line)  // httplib waits on a header line with control bytes: printable ASCII only
      if ((static_cast<unsigned char>(c) < ' ' && c != '\t') || static_cast<unsigned char>(c) >= 0x7f) header = false;
    if (first || (header && !is_framing_header(line))) {
      out.append(line);
      out += "\r\n";
    }
    at = nl + 2;
  }
  out += "Content-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n";
  out.append(body);
  return out;
}

struct ApiHarness::Impl {
  fs::path dir = scratch_root();
  std::unique_ptr<jobs::Store> store;
  std::unique_ptr<jobs::Spool> spool;
  std::unique_ptr<jobs::Controller> controller;
  std::unique_ptr<jobs::ApiServer> server;
  std::thread serving;
  int port = 0;

  Impl() {
    fs::remove_all(dir);
    fs::create_directories(dir);
    store = std::make_unique<jobs::Store>(dir / "jobs.db");
    spool = std::make_unique<jobs::Spool>(dir / "spool");
    std::vector<jobs::DeviceConfig> devices = {{"cutter", "cutter", "silhouette-cameo-4", "sim"},
                                               {"printer", "printer", "prusa-mk3s", "sim"}};
    jobs::ControllerOptions co;
    co.work_root = dir / "work";
    co.dry_run = true;
    controller = std::make_unique<jobs::Controller>(*store, *spool, devices, co);
    jobs::ApiOptions ao;
    ao.port = 0;
    ao.token = std::string(kApiToken);
    ao.max_body_bytes = 1u << 20;
    ao.sse_poll = std::chrono::milliseconds(1);
    server = std::make_unique<jobs::ApiServer>(*controller, *store, *spool, ao);
    port = server->bind();
    serving = std::thread([this] { server->serve(); });
  }
  ~Impl() {
    server->stop();
    if (serving.joinable()) serving.join();
    server.reset();
    controller.reset();
    spool.reset();
    store.reset();
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

ApiHarness::ApiHarness() : impl_(std::make_unique<Impl>()) {}
ApiHarness::~ApiHarness() = default;

std::string ApiHarness::exchange(std::string_view input) {
  const std::optional<std::string> framed = frame_request(input);
  if (!framed) return {};
  const std::string& raw = *framed;
  if (std::getenv("COVERIT_FUZZ_API_SHOW")) std::fprintf(stderr, "---- request:\n%s\n----\n", raw.c_str());
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(impl_->port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  // Thousands of connections a second can run the loopback out of ports for a moment
  // (EADDRNOTAVAIL): that is the harness's, so it tries again for up to 2 s.
  int fd = -1;
  for (int attempt = 0;; ++attempt) {
    fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw std::runtime_error(std::string("socket(): ") + std::strerror(errno));
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0) break;
    const int err = errno;
    ::close(fd);
    if (attempt >= 200) throw std::runtime_error(std::string("cannot connect to the fuzzed API: ") + std::strerror(err));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // The server may answer and close before it has read everything (413, a bad request
  // line): a failed send is not a finding. The request says Connection: close, so the
  // server closes once it has answered (a half-close would not do: httplib takes a
  // half-closed peer for gone and does not answer).
  std::size_t sent = 0;
  while (sent < raw.size()) {
    const ssize_t n = ::send(fd, raw.data() + sent, raw.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string answer;
  // A real hang is libFuzzer's -timeout (1 s) to report, with its stack; this deadline only
  // ends the exchange, generously, so that a loaded machine does not make false findings.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  bool closed = false;
  for (;;) {
    // An event stream never ends by itself: its headers are the whole answer.
    if (answer.find("text/event-stream") != std::string::npos && answer.find("\r\n\r\n") != std::string::npos) {
      closed = true;
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      closed = true;
      break;
    }
    answer.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (!closed) throw Violation("the API neither answered nor closed the connection within 5 s");
  // One request per connection: the status line is the answer's first line (a body may
  // quote "HTTP/1.1 500" back, e.g. in a refused file name).
  if (answer.rfind("HTTP/1.1 500", 0) == 0) {
    const std::size_t body = answer.find("\r\n\r\n");
    const std::string_view rest = body == std::string::npos ? std::string_view() : std::string_view(answer).substr(body, 200);
    if (rest.find("\"spool\"") == std::string_view::npos) throw Violation("the API answered 500 (a handler threw): " + answer.substr(0, 400));
  }
  return answer;
}

void run_api(std::string_view bytes) {
  static std::unique_ptr<ApiHarness> harness;
  static int used = 0;
  if (!harness || ++used % 500 == 0) {
    harness.reset();
    harness = std::make_unique<ApiHarness>();
  }
  (void)harness->exchange(bytes);
}

}  // namespace coverit::fuzz
