#include "jobs/api_server.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <httplib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/common/json_integer.hpp"

namespace coverit::jobs {

namespace fs = std::filesystem;
using nlohmann::json;

std::string load_or_make_token(const fs::path& data_dir) {
  const fs::path file = data_dir / "token";
  std::error_code ec;
  fs::create_directories(data_dir, ec);
  if (ec) throw std::runtime_error("cannot create the data folder " + data_dir.string() + ": " + ec.message());
  for (int attempt = 0; attempt < 2; ++attempt) {
    struct stat st {};
    if (::stat(file.c_str(), &st) == 0) {
      if (st.st_mode & 077) throw std::runtime_error(file.string() + ": the token file must be readable by its owner only (chmod 600)");
      std::ifstream in(file);
      std::string t;
      std::getline(in, t);
      if (t.size() < 32) throw std::runtime_error(file.string() + ": the token is missing or too short (delete the file to make a new one)");
      return t;
    }
    std::random_device rd;
    std::string t;
    static const char* hex = "0123456789abcdef";
    for (int i = 0; i < 32; ++i) {
      const unsigned v = rd() & 0xff;
      t += hex[v >> 4];
      t += hex[v & 15];
    }
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
      if (errno == EEXIST) continue;  // another process made it first: read theirs
      throw std::runtime_error("cannot create " + file.string() + ": " + std::strerror(errno));
    }
    const std::string line = t + "\n";
    const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
    ::close(fd);
    if (!ok) throw std::runtime_error("cannot write " + file.string());
    return t;
  }
  throw std::runtime_error("cannot read or create " + file.string());
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Every byte of the longer string is visited; differences (and the length difference)
  // are OR-ed together, so the loop never stops early.
  const std::size_t n = std::max(a.size(), b.size());
  volatile unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff = static_cast<unsigned char>(diff | (x ^ y));
  }
  return diff == 0;
}

bool decode_base64(const std::string& in, std::string& out) {
  out.clear();
  unsigned buf = 0;
  int bits = 0;
  for (char c : in) {
    int v;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else if (c == '=') break;
    else if (c == '\n' || c == '\r') continue;
    else return false;
    buf = (buf << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buf >> bits) & 0xff);
    }
  }
  return true;
}

namespace {

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump() + "\n", "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& code, const std::string& message) {
  send_json(res, status, {{"error", {{"code", code}, {"message", message}}}});
}

void send_op(httplib::Response& res, const OpResult& r) {
  if (r.ok()) send_json(res, r.http, to_json(r.job));
  else send_error(res, r.http, r.code, r.message);
}

json device_json(const DeviceStatus& s) {
  return {{"name", s.config.name},   {"kind", s.config.kind}, {"profile", s.config.profile}, {"port", s.config.port},
          {"simulated", s.simulated}, {"status", s.status},    {"job", s.job},                {"queued", s.queued},
          {"port_now", s.port_now}};
}

bool parse_id(const std::string& s, std::int64_t& id) {
  if (s.empty() || s.size() > 18) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  id = std::stoll(s);
  return id > 0;
}

}  // namespace

ApiServer::ApiServer(Controller& controller, Store& store, const Spool& spool, ApiOptions options)
    : controller_(controller), store_(store), spool_(spool), options_(std::move(options)), http_(std::make_unique<httplib::Server>()) {
  if (options_.token.empty()) throw std::invalid_argument("ApiServer: empty token");
  routes();
}

ApiServer::~ApiServer() { stop(); }

int ApiServer::bind() {
  if (options_.port == 0) port_ = http_->bind_to_any_port(options_.bind);
  else port_ = http_->bind_to_port(options_.bind, options_.port) ? options_.port : -1;
  if (port_ <= 0) throw std::runtime_error("cannot listen on " + options_.bind + ":" + std::to_string(options_.port) + " (in use, or no such address)");
  return port_;
}

void ApiServer::serve() {
  {
    std::lock_guard lock(serve_mu_);
    if (stopping_) return;
    serving_ = true;
  }
  http_->listen_after_bind();
  std::lock_guard lock(serve_mu_);
  serving_ = false;
}

void ApiServer::stop() {
  bool serving = false;
  {
    std::lock_guard lock(serve_mu_);
    stopping_ = true;
    serving = serving_;
  }
  if (!http_ || !serving) return;
  // httplib's stop() does nothing until the accept loop runs: wait for it (5 s at most,
  // in case listening failed), then stop it.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!http_->is_running() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  http_->stop();
}

void ApiServer::routes() {
  auto& s = *http_;
  s.set_payload_max_length(options_.max_body_bytes);
  s.set_read_timeout(30, 0);
  s.set_write_timeout(30, 0);
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    // Health and the web UI's static files need no token (the UI asks for it).
    if (req.path == "/api/v1/health" || req.path.rfind("/api/", 0) != 0) return httplib::Server::HandlerResponse::Unhandled;
    const std::string want = "Bearer " + options_.token;
    if (!constant_time_equal(req.get_header_value("Authorization"), want)) {
      send_error(res, 401, "unauthorized", "this request needs the daemon's token (Authorization: Bearer TOKEN; the token is in DATA_DIR/token)");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const int st = res.status;
    if (st == 413) send_error(res, 413, "too_large", "the request body is larger than the daemon's limit (max_body_mb)");
    else if (st == 404) send_error(res, 404, "not_found", "no such route (the API lives under /api/v1/)");
    else send_error(res, st, "http_" + std::to_string(st), "request refused");
  });

  if (!options_.projects.root.empty()) {
    projects_ = std::make_unique<ProjectsApi>(controller_, spool_, options_.projects);
    projects_->register_routes(s);
  }

  s.Get("/api/v1/health", [](const httplib::Request&, httplib::Response& res) {
    send_json(res, 200, {{"status", "ok"}, {"version", COVERIT_VERSION}, {"api", 1}});
  });

  s.Get("/api/v1/devices", [this](const httplib::Request&, httplib::Response& res) {
    json out = json::array();
    for (const auto& d : controller_.device_status()) out.push_back(device_json(d));
    send_json(res, 200, {{"devices", out}});
  });
  s.Get(R"(/api/v1/devices/([^/]+))", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    for (const auto& d : controller_.device_status())
      if (d.config.name == name) return send_json(res, 200, device_json(d));
    send_error(res, 404, "unknown_device", "no device '" + name + "' is configured");
  });

  // Detected serial ports and USB devices, the profiles their USB ids match, the
  // configured device on each, and every configured device's presence (jobs/detect.hpp).
  s.Get("/api/v1/ports", [this](const httplib::Request&, httplib::Response& res) { send_json(res, 200, controller_.ports_json()); });

  // ?state=queued,running (any of), ?after=ID (ids above), ?limit=N (1..10000): a page,
  // with "next_after" to ask for the next one when the page is full.
  s.Get("/api/v1/jobs", [this](const httplib::Request& req, httplib::Response& res) {
    std::vector<JobState> states;
    if (req.has_param("state")) {
      const std::string v = req.get_param_value("state");
      std::size_t at = 0;
      while (at <= v.size()) {
        const std::size_t comma = std::min(v.find(',', at), v.size());
        const std::string name = v.substr(at, comma - at);
        const auto st = parse_state(name);
        if (!st)
          return send_error(res, 400, "bad_request", "query 'state': '" + name + "' is no job state (queued, preparing, running, paused, done, failed, cancelled, interrupted)");
        states.push_back(*st);
        at = comma + 1;
      }
    }
    std::int64_t after = 0, limit = 0;
    if (req.has_param("after") && req.get_param_value("after") != "0" && !parse_id(req.get_param_value("after"), after))
      return send_error(res, 400, "bad_request", "query 'after': a job id (integer ≥ 0)");
    if (req.has_param("limit") && (!parse_id(req.get_param_value("limit"), limit) || limit < 1 || limit > 10000))
      return send_error(res, 400, "bad_request", "query 'limit': an integer 1..10000");
    json out = json::array();
    const auto jobs = store_.list_page(states, after, static_cast<std::size_t>(limit));
    for (const auto& j : jobs) out.push_back(to_json(j));
    json body = {{"jobs", out}};
    if (limit && !jobs.empty() && jobs.size() == static_cast<std::size_t>(limit)) body["next_after"] = jobs.back().id;
    send_json(res, 200, body);
  });

  s.Post("/api/v1/jobs", [this](const httplib::Request& req, httplib::Response& res) {
    json body = json::parse(req.body, nullptr, false);
    if (body.is_discarded()) return send_error(res, 400, "malformed_json", "the request body is not valid JSON");
    if (!body.is_object()) return send_error(res, 400, "bad_request", "the request body must be a JSON object");
    static const std::set<std::string> known = {"kind", "device", "priority", "depends_on", "options", "file"};
    for (const auto& [k, v] : body.items()) {
      (void)v;
      if (!known.count(k)) return send_error(res, 400, "bad_request", "unknown field '" + k + "'");
    }
    Job job;
    if (!body.contains("kind") || !body["kind"].is_string() || !parse_kind(body["kind"].get<std::string>()))
      return send_error(res, 400, "bad_request", "field 'kind': one of prepare, cut, print");
    job.kind = *parse_kind(body["kind"].get<std::string>());
    if (body.contains("device")) {
      if (!body["device"].is_string()) return send_error(res, 400, "bad_request", "field 'device': a device name");
      job.device = body["device"].get<std::string>();
    }
    if (body.contains("priority")) {
      if (!json_integer_in(body["priority"], -1000, 1000))
        return send_error(res, 400, "bad_request", "field 'priority': an integer -1000..1000 (higher runs first)");
      job.priority = body["priority"].get<int>();
    }
    if (body.contains("depends_on")) {
      if (!body["depends_on"].is_number_unsigned()) return send_error(res, 400, "bad_request", "field 'depends_on': a job id");
      job.depends_on = body["depends_on"].get<std::int64_t>();
    }
    if (body.contains("options")) {
      if (!body["options"].is_object()) return send_error(res, 400, "bad_request", "field 'options': an object");
      job.options = body["options"];
    }
    std::string name, bytes;
    const bool has_file = body.contains("file");
    if (has_file) {
      const json& f = body["file"];
      if (!f.is_object() || !f.contains("name") || !f["name"].is_string())
        return send_error(res, 400, "bad_request", "field 'file': {\"name\": FILE, \"content\": TEXT} or {\"name\", \"content_base64\"}");
      name = f["name"].get<std::string>();
      if (!is_safe_upload_name(name))
        return send_error(res, 400, "bad_file_name", "field 'file.name': '" + name + "' is not a plain file name (no folders, no '..', no leading '.')");
      if (f.contains("content") && f["content"].is_string()) bytes = f["content"].get<std::string>();
      else if (f.contains("content_base64") && f["content_base64"].is_string()) {
        if (!decode_base64(f["content_base64"].get<std::string>(), bytes))
          return send_error(res, 400, "bad_request", "field 'file.content_base64': not base64");
      } else {
        return send_error(res, 400, "bad_request", "field 'file': needs 'content' (text) or 'content_base64'");
      }
    }
    if (const OpResult c = controller_.check(job, has_file); !c.ok()) return send_op(res, c);
    if (has_file) {
      try {
        job.input = spool_.put(name, bytes);
      } catch (const std::exception& e) {
        return send_error(res, 500, "spool", e.what());
      }
    }
    OpResult r = controller_.submit(job);
    if (r.ok()) r.http = 201;
    send_op(res, r);
  });

  s.Get(R"(/api/v1/jobs/([^/]+))", [this](const httplib::Request& req, httplib::Response& res) {
    std::int64_t id = 0;
    if (!parse_id(req.matches[1], id)) return send_error(res, 400, "bad_request", "a job id is a positive integer");
    const auto j = store_.get(id);
    if (!j) return send_error(res, 404, "not_found", "no job " + std::to_string(id));
    send_json(res, 200, to_json(*j));
  });

  s.Post(R"(/api/v1/jobs/([^/]+)/(cancel|pause|resume|restart))", [this](const httplib::Request& req, httplib::Response& res) {
    std::int64_t id = 0;
    if (!parse_id(req.matches[1], id)) return send_error(res, 400, "bad_request", "a job id is a positive integer");
    const std::string op = req.matches[2];
    if (op == "cancel") send_op(res, controller_.cancel(id));
    else if (op == "pause") send_op(res, controller_.pause(id));
    else if (op == "resume") send_op(res, controller_.resume(id));
    else send_op(res, controller_.restart(id));
  });

  s.Get(R"(/api/v1/jobs/([^/]+)/artifacts)", [this](const httplib::Request& req, httplib::Response& res) {
    std::int64_t id = 0;
    if (!parse_id(req.matches[1], id)) return send_error(res, 400, "bad_request", "a job id is a positive integer");
    const auto j = store_.get(id);
    if (!j) return send_error(res, 404, "not_found", "no job " + std::to_string(id));
    json out = json::array();
    for (const auto& a : j->artifacts) out.push_back(to_json(a));
    send_json(res, 200, {{"input", to_json(j->input)}, {"artifacts", out}});
  });

  s.Get(R"(/api/v1/jobs/([^/]+)/artifacts/([^/]+))", [this](const httplib::Request& req, httplib::Response& res) {
    std::int64_t id = 0;
    if (!parse_id(req.matches[1], id)) return send_error(res, 400, "bad_request", "a job id is a positive integer");
    const auto j = store_.get(id);
    if (!j) return send_error(res, 404, "not_found", "no job " + std::to_string(id));
    const std::string want = req.matches[2];
    // The last artifact of that name (a resumed job keeps the recordings of every run).
    for (auto it = j->artifacts.rbegin(); it != j->artifacts.rend(); ++it)
      if (it->name == want || it->hash == want) {
        try {
          res.set_content(spool_.read(it->hash), "application/octet-stream");
        } catch (const std::exception& e) {
          send_error(res, 500, "spool", e.what());
        }
        return;
      }
    send_error(res, 404, "not_found", "job " + std::to_string(id) + " has no artifact '" + want + "'");
  });

  s.Get("/api/v1/events", [this](const httplib::Request& req, httplib::Response& res) {
    std::int64_t since = -1, job = 0;
    if (req.has_param("since")) {
      const std::string v = req.get_param_value("since");
      if (v != "0" && !parse_id(v, since)) return send_error(res, 400, "bad_request", "parameter 'since': an event id ≥ 0");
      if (v == "0") since = 0;
    }
    if (req.has_param("job") && !parse_id(req.get_param_value("job"), job))
      return send_error(res, 400, "bad_request", "parameter 'job': a job id");
    if (since < 0) {
      const auto latest = store_.events_after(0, 1u << 30);
      since = latest.empty() ? 0 : latest.back().id;
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider("text/event-stream", [this, since, job](size_t, httplib::DataSink& sink) mutable {
      int idle = 0;
      while (!stopping_) {
        if (!sink.is_writable()) return false;
        std::vector<Event> ev;
        try {
          ev = store_.events_after(since);
        } catch (const std::exception&) {
        }
        for (const Event& e : ev) {
          since = e.id;
          if (job && e.job_id != job) continue;
          const std::string msg = "id: " + std::to_string(e.id) + "\nevent: " + e.type + "\ndata: " + e.data.dump() + "\n\n";
          if (!sink.write(msg.data(), msg.size())) return false;
        }
        if (ev.empty()) {
          const std::string keep = ": keep-alive\n\n";
          if (++idle % 25 == 0 && !sink.write(keep.data(), keep.size())) return false;
          std::this_thread::sleep_for(options_.sse_poll);
        }
      }
      sink.done();
      return true;
    });
  });
}

}  // namespace coverit::jobs
