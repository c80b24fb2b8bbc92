#pragma once
// The HTTP API of coveritd (jobs/api_server.hpp) as a fuzz entry point: a real ApiServer
// with its Controller, Store and Spool in a scratch folder, listening on a loopback port,
// gets the input as one HTTP request: the request line and headers up to the first blank
// line, the rest the body (frame_request). The controller is not started, so submitted
// jobs stay queued: what is fuzzed is the request handling, not the job runs. The store
// lives on between inputs, so an input can act on the jobs earlier ones made.
//
// The API answers bad requests with 4xx and a JSON error; a 500 that is not a spool I/O
// error means a route handler threw (httplib turns an escaped exception into 500), and is
// a finding, as is a connection the server neither answers nor closes (libFuzzer's
// -timeout reports it after 1 s; the harness gives up after 5 s).
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace coverit::fuzz {

/// The token the fuzz server wants ("Authorization: Bearer " + kApiToken): the seeds and
/// the dictionary carry it, so the fuzzer reaches the routes behind the check.
inline constexpr std::string_view kApiToken = "fuzz0123456789abcdef0123456789abcdef";

/// The input as the request sent: its request line, its header lines (NAME: VALUE in
/// printable ASCII, up to the first blank line) less the ones that frame the message (Content-Length,
/// Transfer-Encoding, Connection, Expect), then Content-Length of the rest, Connection:
/// close, the rest as the body. So the server never waits for bytes that do not come.
/// nullopt (nothing is sent) when the first line is not METHOD /TARGET HTTP/1.x.
std::optional<std::string> frame_request(std::string_view input);

class ApiHarness {
public:
  ApiHarness();
  ~ApiHarness();
  ApiHarness(const ApiHarness&) = delete;
  ApiHarness& operator=(const ApiHarness&) = delete;

  /// Sends frame_request(input), returns everything the server answered until it closed
  /// ("" when nothing was sent).
  /// Throws Violation on a finding (see above).
  std::string exchange(std::string_view input);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One input through a harness made on first use, renewed every 500 inputs so that the
/// job table stays small (a listing of every job stays fast).
void run_api(std::string_view bytes);

}  // namespace coverit::fuzz
