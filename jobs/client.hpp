#pragma once
// A small blocking client of the coveritd API (used by `coverit send|jobs|watch|cancel|
// pause|resume` and the tests). Every call has a deadline; device trouble never throws.
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace coverit::jobs {

struct ClientOptions {
  std::string host = "127.0.0.1";   ///< daemon address
  int port = 8787;                  ///< daemon port
  std::string token;                ///< sent as "Authorization: Bearer TOKEN" (empty: none)
  std::chrono::milliseconds timeout{30000};  ///< connect, read and write timeout of each request (ms)
};

struct HttpReply {
  int status = 0;       ///< HTTP status; 0: no connection (error says why)
  std::string body;
  std::string error;    ///< transport trouble
  /// The body as JSON (discarded value when it is not JSON).
  nlohmann::json json() const { return nlohmann::json::parse(body, nullptr, false); }
};

/// method: "GET" or "POST"; body sent as application/json when non-empty.
HttpReply http_request(const ClientOptions& o, const std::string& method, const std::string& path, const std::string& body = "");

/// Reads the event stream (GET path) and calls on_event(type, data) per event until it
/// returns false, the stream ends or the deadline passes. Returns the reply (status).
HttpReply read_events(const ClientOptions& o, const std::string& path, std::chrono::steady_clock::time_point deadline,
                      const std::function<bool(const std::string& type, const nlohmann::json& data)>& on_event);

/// Encodes standard base64 with padding.
std::string encode_base64(const std::string& bytes);

}  // namespace coverit::jobs
