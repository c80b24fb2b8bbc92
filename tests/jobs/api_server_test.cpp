// jobs/api_server + jobs/client: the HTTP API in-process on a free port: health without
// a token, 401 without or with a wrong token, 400 for a path-traversal upload name and
// malformed JSON, 413 for an oversized body, 404 for an unknown device — each leaving the
// store and the spool as they were — and a cut job submitted, watched on the event stream
// to its end, and its recording fetched.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <thread>

#include "jobs/api_server.hpp"
#include "jobs/client.hpp"
#include "tests/jobs/fixtures.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace coverit::jobs;
using namespace std::chrono_literals;

namespace {

std::size_t files_in(const std::filesystem::path& d) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(d)) {
    (void)e;
    ++n;
  }
  return n;
}

struct Daemon {
  std::filesystem::path dir = test::temp_dir();
  Store store{dir / "jobs.db"};
  Spool spool{dir / "spool"};
  Controller controller;
  std::string token = load_or_make_token(dir);
  ApiServer server;
  std::thread thread;
  ClientOptions client;

  static ControllerOptions copts(const std::filesystem::path& d) {
    ControllerOptions o;
    o.work_root = d / "jobs";
    o.sim_speed = 200;
    return o;
  }
  static ApiOptions aopts(const std::string& token) {
    ApiOptions a;
    a.port = 0;
    a.token = token;
    a.max_body_bytes = 64 * 1024;
    return a;
  }
  Daemon()
      : controller(store, spool, {{"cut-a", "cutter", "silhouette-cameo-4", "sim"}, {"print-a", "printer", "generic-marlin2", "sim"}}, copts(dir)),
        server(controller, store, spool, aopts(token)) {
    client.port = server.bind();
    client.token = token;
    client.timeout = 60s;
    controller.start();
    thread = std::thread([this] { server.serve(); });
  }
  ~Daemon() {
    server.stop();
    thread.join();
    controller.stop();
  }
  ClientOptions anonymous() const {
    ClientOptions o = client;
    o.token.clear();
    return o;
  }
};

std::string submit_body(const std::string& name, const std::string& device, const std::string& content) {
  return nlohmann::json{{"kind", "cut"}, {"device", device}, {"file", {{"name", name}, {"content", content}}}}.dump();
}

void expect_json_error(const HttpReply& r, int status, const std::string& code) {
  EXPECT_EQ(r.status, status) << r.body << r.error;
  const auto j = r.json();
  ASSERT_TRUE(j.is_object()) << r.body;
  ASSERT_TRUE(j.contains("error")) << r.body;
  EXPECT_EQ(j["error"]["code"], code) << r.body;
  EXPECT_FALSE(j["error"]["message"].get<std::string>().empty());
}

}  // namespace

TEST(ApiServer, TokenIsMadeOnceWithMode0600) {
  Daemon d;
  struct stat st {};
  ASSERT_EQ(::stat((d.dir / "token").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(load_or_make_token(d.dir), d.token);
  EXPECT_EQ(d.token.size(), 64u);
}

TEST(ApiServer, HealthNeedsNoTokenEverythingElseDoes) {
  Daemon d;
  const auto h = http_request(d.anonymous(), "GET", "/api/v1/health");
  EXPECT_EQ(h.status, 200) << h.error;
  EXPECT_EQ(h.json()["status"], "ok");
  for (const char* path : {"/api/v1/jobs", "/api/v1/devices", "/api/v1/jobs/1", "/api/v1/events", "/api/v1/ports"})
    expect_json_error(http_request(d.anonymous(), "GET", path), 401, "unauthorized");
  ClientOptions wrong = d.client;
  wrong.token = std::string(64, '0');
  expect_json_error(http_request(wrong, "GET", "/api/v1/jobs"), 401, "unauthorized");
  expect_json_error(http_request(d.anonymous(), "POST", "/api/v1/jobs", submit_body("a.json", "cut-a", test::square_layout(1))), 401,
                    "unauthorized");
  EXPECT_TRUE(d.store.list().empty());
  const auto ok = http_request(d.client, "GET", "/api/v1/devices");
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(ok.json()["devices"].size(), 2u);
}

TEST(ApiServer, RejectedRequestsChangeNothing) {
  Daemon d;
  const std::string layout = test::square_layout(2);
  for (const char* bad : {"../escape.json", "..", "/etc/cron.d/x.json", "sub/dir.json", ".hidden.json"})
    expect_json_error(http_request(d.client, "POST", "/api/v1/jobs", submit_body(bad, "cut-a", layout)), 400, "bad_file_name");
  expect_json_error(http_request(d.client, "POST", "/api/v1/jobs", "{\"kind\": \"cut\", "), 400, "malformed_json");
  expect_json_error(http_request(d.client, "POST", "/api/v1/jobs", "[1,2]"), 400, "bad_request");
  expect_json_error(http_request(d.client, "POST", "/api/v1/jobs", submit_body("a.json", "no-such-device", layout)), 404, "unknown_device");
  expect_json_error(http_request(d.client, "GET", "/api/v1/devices/no-such-device"), 404, "unknown_device");
  const std::string huge(100 * 1024, 'x');
  expect_json_error(http_request(d.client, "POST", "/api/v1/jobs", submit_body("a.json", "cut-a", huge)), 413, "too_large");
  expect_json_error(http_request(d.client, "POST", "/api/v1/jobs/12/cancel"), 404, "not_found");
  expect_json_error(http_request(d.client, "POST", "/api/v1/jobs/abc/cancel"), 400, "bad_request");
  EXPECT_TRUE(d.store.list().empty());
  EXPECT_EQ(files_in(d.spool.dir()), 0u);
  EXPECT_FALSE(std::filesystem::exists(d.dir / "escape.json"));
  EXPECT_FALSE(std::filesystem::exists(d.dir.parent_path() / "escape.json"));
}

TEST(ApiServer, SubmitWatchAndFetchTheRecording) {
  Daemon d;
  const auto r = http_request(d.client, "POST", "/api/v1/jobs", submit_body("squares.json", "cut-a", test::square_layout(3)));
  ASSERT_EQ(r.status, 201) << r.body;
  const std::int64_t id = r.json()["id"];
  std::string last;
  const auto ev = read_events(d.client, "/api/v1/events?since=0&job=" + std::to_string(id), std::chrono::steady_clock::now() + 300s,
                              [&](const std::string& type, const nlohmann::json& data) {
                                if (type == "state") last = data["state"];
                                return last != "done" && last != "failed" && last != "cancelled";
                              });
  EXPECT_EQ(ev.status, 200) << ev.error;
  EXPECT_EQ(last, "done");
  const auto j = http_request(d.client, "GET", "/api/v1/jobs/" + std::to_string(id)).json();
  EXPECT_EQ(j["state"], "done");
  EXPECT_EQ(j["progress"]["paths_acked"], j["progress"]["paths_total"]);
  const auto rec = http_request(d.client, "GET", "/api/v1/jobs/" + std::to_string(id) + "/artifacts/recording.json");
  ASSERT_EQ(rec.status, 200);
  EXPECT_GT(rec.json()["cuts"].size(), 0u);
  expect_json_error(http_request(d.client, "GET", "/api/v1/jobs/" + std::to_string(id) + "/artifacts/..%2Fjobs.db"), 404, "not_found");
  expect_json_error(http_request(d.client, "POST", "/api/v1/jobs/" + std::to_string(id) + "/resume"), 409, "conflict");
  expect_json_error(http_request(d.client, "POST", "/api/v1/jobs/" + std::to_string(id) + "/restart"), 409, "conflict");
  const auto list = http_request(d.client, "GET", "/api/v1/jobs").json();
  EXPECT_EQ(list["jobs"].size(), 1u);
}

TEST(Base64, RoundTrip) {
  for (const std::string& s : {std::string(""), std::string("a"), std::string("ab"), std::string("abc"), std::string("\x00\xff\x10 binary", 10)}) {
    std::string back;
    ASSERT_TRUE(decode_base64(encode_base64(s), back));
    EXPECT_EQ(back, s);
  }
  EXPECT_EQ(encode_base64("Man"), "TWFu");
  std::string out;
  EXPECT_FALSE(decode_base64("ab$c", out));
}

TEST(ConstantTimeEqual, ComparesWholeStrings) {
  EXPECT_TRUE(constant_time_equal("", ""));
  EXPECT_TRUE(constant_time_equal("Bearer abc", "Bearer abc"));
  EXPECT_FALSE(constant_time_equal("Bearer abc", "Bearer abd"));  // last byte differs
  EXPECT_FALSE(constant_time_equal("Bearer abc", "Xearer abc"));  // first byte differs
  EXPECT_FALSE(constant_time_equal("Bearer abc", "Bearer ab"));   // a prefix is not equal
  EXPECT_FALSE(constant_time_equal("Bearer ab", "Bearer abc"));
  EXPECT_FALSE(constant_time_equal("", "x"));
  EXPECT_FALSE(constant_time_equal(std::string_view("a\0", 2), "a"));  // a NUL byte counts
}

TEST(ApiServer, NearMissTokensAreRefused) {
  Daemon d;
  for (std::size_t at : {std::size_t{0}, d.token.size() / 2, d.token.size() - 1}) {
    ClientOptions o = d.client;
    o.token[at] = o.token[at] == 'a' ? 'b' : 'a';
    expect_json_error(http_request(o, "GET", "/api/v1/jobs"), 401, "unauthorized");
  }
  ClientOptions longer = d.client;
  longer.token += "0";
  expect_json_error(http_request(longer, "GET", "/api/v1/jobs"), 401, "unauthorized");
  ClientOptions shorter = d.client;
  shorter.token.pop_back();
  expect_json_error(http_request(shorter, "GET", "/api/v1/jobs"), 401, "unauthorized");
  EXPECT_EQ(http_request(d.client, "GET", "/api/v1/jobs").status, 200);
}

TEST(ApiServer, PortsListsDetectedPortsAndEachDevicesPresence) {
  Daemon d;
  const auto r = http_request(d.client, "GET", "/api/v1/ports");
  ASSERT_EQ(r.status, 200) << r.body;
  const auto j = r.json();
  ASSERT_TRUE(j["ports"].is_array());  // whatever this machine has plugged in
  for (const auto& p : j["ports"]) {
    EXPECT_TRUE(p["kind"] == "serial" || p["kind"] == "usb") << p;
    EXPECT_TRUE(p["profiles"].is_array()) << p;
  }
  ASSERT_EQ(j["devices"].size(), 2u);
  for (const auto& dev : j["devices"]) {
    EXPECT_TRUE(dev["simulated"].get<bool>());
    EXPECT_TRUE(dev["present"].get<bool>());  // a simulator is always there
  }
  const auto devs = http_request(d.client, "GET", "/api/v1/devices").json();
  EXPECT_EQ(devs["devices"][0]["status"], "idle");
  EXPECT_EQ(devs["devices"][0]["port_now"], "sim");
}

TEST(ApiServer, JobsAreListedInPagesAndByState) {
  Daemon d;
  for (int i = 0; i < 5; ++i)
    ASSERT_EQ(http_request(d.client, "POST", "/api/v1/jobs",
                           submit_body("p" + std::to_string(i) + ".json", "cut-a", test::square_layout(1)))
                  .status,
              201);
  std::vector<std::int64_t> seen;
  std::string after = "0";
  for (int page = 0; page < 10; ++page) {
    const auto r = http_request(d.client, "GET", "/api/v1/jobs?limit=2&after=" + after);
    ASSERT_EQ(r.status, 200) << r.body;
    const auto j = r.json();
    for (const auto& job : j["jobs"]) seen.push_back(job["id"].get<std::int64_t>());
    EXPECT_LE(j["jobs"].size(), 2u);
    if (!j.contains("next_after")) break;
    after = std::to_string(j["next_after"].get<std::int64_t>());
  }
  ASSERT_EQ(seen.size(), 5u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_LT(seen[i - 1], seen[i]);
  // Every state named: all five; a state no job is in: none.
  const auto all = http_request(d.client, "GET", "/api/v1/jobs?state=queued,preparing,running,paused,done,failed,cancelled,interrupted");
  ASSERT_EQ(all.status, 200);
  EXPECT_EQ(all.json()["jobs"].size(), 5u);
  EXPECT_EQ(http_request(d.client, "GET", "/api/v1/jobs?state=cancelled").json()["jobs"].size(), 0u);
  expect_json_error(http_request(d.client, "GET", "/api/v1/jobs?state=bogus"), 400, "bad_request");
  expect_json_error(http_request(d.client, "GET", "/api/v1/jobs?limit=0"), 400, "bad_request");
  expect_json_error(http_request(d.client, "GET", "/api/v1/jobs?after=-3"), 400, "bad_request");
}
