// dist/: the udev rules give every USB id of the shipped profiles (cutters on raw USB,
// printers on their serial port) to the group coverit and name no id no profile has; the
// systemd unit runs coveritd as its own user with a state folder and hardening; and
// `cmake --install` puts the programs, the profiles, the unit, the sysusers file and the
// rules where they belong under the prefix.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "jobs/detect.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace coverit::jobs;
namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Rule {
  std::string subsystem, vendor, product;  // product empty: any product of the vendor
  std::string line;
};

std::vector<Rule> udev_rules(const std::string& text) {
  std::vector<Rule> out;
  std::istringstream in(text);
  std::string line;
  const std::regex sub(R"(SUBSYSTEM=="([a-z]+)\")"), vid(R"(ATTRS?\{idVendor\}=="([0-9a-f]{4})\")"), pid(R"(ATTRS?\{idProduct\}=="([0-9a-f]{4})\")");
  while (std::getline(in, line)) {
    std::smatch m;
    if (line.empty() || line[0] == '#' || !std::regex_search(line, m, vid)) continue;
    Rule r;
    r.line = line;
    r.vendor = m[1];
    if (std::regex_search(line, m, pid)) r.product = m[1];
    if (std::regex_search(line, m, sub)) r.subsystem = m[1];
    out.push_back(r);
  }
  return out;
}

std::string hex4(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04x", v);
  return b;
}

}  // namespace

TEST(ServiceFiles, UdevRulesCoverEveryProfileUsbIdAndNothingElse) {
  const auto rules = udev_rules(read_text(fs::path(COVERIT_SOURCE_DIR) / "dist/udev/70-coverit.rules"));
  ASSERT_FALSE(rules.empty());
  for (const Rule& r : rules) {
    EXPECT_NE(r.line.find("GROUP=\"coverit\""), std::string::npos) << r.line;
    EXPECT_NE(r.line.find("MODE=\"0660\""), std::string::npos) << r.line;
  }
  auto covered = [&](const std::string& subsystem, const std::string& v, const std::string& p) {
    for (const Rule& r : rules)
      if (r.subsystem == subsystem && r.vendor == v && (r.product.empty() || r.product == p)) return true;
    return false;
  };
  const auto ids = profile_usb_ids();
  ASSERT_GE(ids.size(), 8u);
  std::set<std::string> known;  // vendor, and vendor:product, of every profile id
  for (const auto& i : ids) {
    const std::string v = hex4(i.vendor_id), p = i.product_id ? hex4(*i.product_id) : "";
    known.insert(v);
    if (!p.empty()) known.insert(v + ":" + p);
    if (i.kind == "cutter") {
      // By product id, or (product-match) any product of the vendor.
      EXPECT_TRUE(i.product_id ? covered("usb", v, p) : covered("usb", v, "")) << i.profile << " " << v << ":" << p;
    } else {
      EXPECT_TRUE(covered("tty", v, p)) << i.profile << " " << v << ":" << p;
    }
  }
  for (const Rule& r : rules) {
    const std::string id = r.product.empty() ? r.vendor : r.vendor + ":" + r.product;
    EXPECT_TRUE(known.count(id)) << "no profile has USB id " << id << ": " << r.line;
  }
  // The product-match cutters: a rule by vendor alone, as their product ids are not listed.
  for (const auto& i : ids) {
    if (!i.product_id) {
      EXPECT_TRUE(covered("usb", hex4(i.vendor_id), "")) << i.profile;
    }
  }
}

TEST(ServiceFiles, CmakeInstallPutsEverythingUnderThePrefix) {
  const fs::path prefix = test::temp_dir() / "prefix";
  const std::string cmd = std::string("\"") + COVERIT_CMAKE_COMMAND + "\" --install \"" + COVERIT_BUILD_DIR + "\" --prefix \"" + prefix.string() +
                          "\" > \"" + (prefix.parent_path() / "install.log").string() + "\" 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_text(prefix.parent_path() / "install.log");
  for (const char* f : {"bin/coverit", "bin/coveritd", "bin/coverit-sim"}) {
    EXPECT_TRUE(fs::is_regular_file(prefix / f)) << f;
    EXPECT_NE(fs::status(prefix / f).permissions() & fs::perms::owner_exec, fs::perms::none) << f;
  }
  const fs::path profiles = prefix / "share/coverit/firmware_profiles";
  for (const auto& e : fs::directory_iterator(fs::path(COVERIT_SOURCE_DIR) / "firmware_profiles/cutters"))
    EXPECT_TRUE(fs::is_regular_file(profiles / "cutters" / e.path().filename())) << e.path().filename();
  for (const auto& e : fs::directory_iterator(fs::path(COVERIT_SOURCE_DIR) / "firmware_profiles/printers"))
    EXPECT_TRUE(fs::is_regular_file(profiles / "printers" / e.path().filename())) << e.path().filename();
  // The installed profiles load (the daemon reads them through COVERIT_PROFILES).
  EXPECT_FALSE(profile_usb_ids(profiles / "cutters", profiles / "printers").empty());
  EXPECT_EQ(read_text(prefix / "lib/udev/rules.d/70-coverit.rules"), read_text(fs::path(COVERIT_SOURCE_DIR) / "dist/udev/70-coverit.rules"));
  EXPECT_TRUE(fs::is_regular_file(prefix / "lib/sysusers.d/coverit.conf"));
  EXPECT_NE(read_text(prefix / "lib/sysusers.d/coverit.conf").find("u coverit"), std::string::npos);
  const std::string unit = read_text(prefix / "lib/systemd/system/coveritd.service");
  ASSERT_FALSE(unit.empty());
  for (const char* want : {"User=coverit", "Group=coverit", "StateDirectory=coveritd", "NoNewPrivileges=yes", "ProtectSystem=strict",
                           "ProtectHome=yes", "PrivateTmp=yes", "CapabilityBoundingSet=\n", "DevicePolicy=closed", "RestrictAddressFamilies=",
                           "--data-dir /var/lib/coveritd", "COVERIT_PROFILES=", "WantedBy=multi-user.target"})
    EXPECT_NE(unit.find(want), std::string::npos) << want;
  EXPECT_FALSE(std::regex_search(unit, std::regex("@[A-Z_]+@"))) << "an unconfigured @VAR@ is left in the unit";
  const std::regex exec(R"(ExecStart=(/\S+/coveritd) )");
  std::smatch m;
  EXPECT_TRUE(std::regex_search(unit, m, exec)) << unit;
  EXPECT_TRUE(fs::is_regular_file(prefix / "share/doc/coverit/daemon.md"));
  // The installed coveritd runs and reads its options.
  const auto help = std::system(("\"" + (prefix / "bin/coveritd").string() + "\" --help > /dev/null 2>&1").c_str());
  EXPECT_EQ(help, 0);
}
