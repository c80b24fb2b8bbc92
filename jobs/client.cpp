#include "jobs/client.hpp"

#include <httplib.h>

namespace coverit::jobs {

namespace {

void configure(httplib::Client& c, const ClientOptions& o) {
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(o.timeout);
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(o.timeout - s);
  c.set_connection_timeout(static_cast<time_t>(s.count()), static_cast<time_t>(us.count()));
  c.set_read_timeout(static_cast<time_t>(s.count()), static_cast<time_t>(us.count()));
  c.set_write_timeout(static_cast<time_t>(s.count()), static_cast<time_t>(us.count()));
}

httplib::Headers headers(const ClientOptions& o) {
  httplib::Headers h;
  if (!o.token.empty()) h.emplace("Authorization", "Bearer " + o.token);
  return h;
}

}  // namespace

HttpReply http_request(const ClientOptions& o, const std::string& method, const std::string& path, const std::string& body) {
  httplib::Client c(o.host, o.port);
  configure(c, o);
  httplib::Result res = method == "POST" ? c.Post(path.c_str(), headers(o), body, "application/json") : c.Get(path.c_str(), headers(o));
  HttpReply r;
  if (!res) {
    r.error = "cannot reach coveritd at " + o.host + ":" + std::to_string(o.port) + " (" + httplib::to_string(res.error()) + ")";
    return r;
  }
  r.status = res->status;
  r.body = res->body;
  return r;
}

HttpReply read_events(const ClientOptions& o, const std::string& path, std::chrono::steady_clock::time_point deadline,
                      const std::function<bool(const std::string&, const nlohmann::json&)>& on_event) {
  httplib::Client c(o.host, o.port);
  configure(c, o);
  std::string buf;
  HttpReply r;
  bool stopped = false;
  auto res = c.Get(
      path.c_str(), headers(o),
      [&](const httplib::Response& resp) {
        r.status = resp.status;
        return resp.status == 200;
      },
      [&](const char* data, size_t n) {
        buf.append(data, n);
        for (std::size_t end; (end = buf.find("\n\n")) != std::string::npos;) {
          const std::string block = buf.substr(0, end);
          buf.erase(0, end + 2);
          std::string type, data_line;
          std::size_t pos = 0;
          while (pos <= block.size()) {
            std::size_t nl = block.find('\n', pos);
            if (nl == std::string::npos) nl = block.size();
            const std::string line = block.substr(pos, nl - pos);
            if (line.rfind("event: ", 0) == 0) type = line.substr(7);
            else if (line.rfind("data: ", 0) == 0) data_line = line.substr(6);
            pos = nl + 1;
          }
          if (!type.empty() && !on_event(type, nlohmann::json::parse(data_line, nullptr, false))) {
            stopped = true;
            return false;
          }
        }
        return std::chrono::steady_clock::now() < deadline;
      });
  if (!res && !stopped && r.status == 0) r.error = "cannot reach coveritd at " + o.host + ":" + std::to_string(o.port) + " (" + httplib::to_string(res.error()) + ")";
  return r;
}

std::string encode_base64(const std::string& bytes) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) | static_cast<unsigned char>(bytes[i + 2]);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace coverit::jobs
