#include "devices/driver/print_journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/error.hpp"

namespace coverit::devices {
namespace {

constexpr std::pair<JournalStatus, const char*> kStatus[] = {{JournalStatus::Printing, "printing"},
                                                             {JournalStatus::Interrupted, "interrupted"},
                                                             {JournalStatus::Done, "done"},
                                                             {JournalStatus::Failed, "failed"},
                                                             {JournalStatus::Cancelled, "cancelled"}};

std::string num(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 4);
  std::string s(buf, r.ptr);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

bool write_all(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::string to_string(JournalStatus s) {
  for (const auto& [v, n] : kStatus)
    if (v == s) return n;
  return "printing";
}

std::string write_journal(const std::filesystem::path& file, const PrintJournal& j) {
  nlohmann::json o{{"schema", 1},
                   {"gcode_file", j.gcode_file},
                   {"file_bytes", j.file_bytes},
                   {"file_hash", std::to_string(j.file_hash)},
                   {"printer", j.printer},
                   {"status", to_string(j.status)},
                   {"layer", j.layer},
                   {"line", j.line},
                   {"byte_offset", j.byte_offset},
                   {"x_mm", j.state.x},
                   {"y_mm", j.state.y},
                   {"z_mm", j.state.z},
                   {"e_mm", j.state.e},
                   {"e_total_mm", j.state.e_total},
                   {"absolute", j.state.absolute},
                   {"e_absolute", j.state.e_absolute},
                   {"feed_mm_min", j.state.feed_mm_min},
                   {"nozzle_c", j.state.nozzle_c},
                   {"bed_c", j.state.bed_c},
                   {"fan", j.state.fan},
                   {"error", j.error}};
  const std::string text = o.dump(1) + "\n";
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  const std::string tmp = file.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return "cannot write " + tmp + ": " + std::strerror(errno);
  const bool ok = write_all(fd, text) && ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok) return "cannot write " + tmp + ": " + std::strerror(err);
  if (::rename(tmp.c_str(), file.c_str()) != 0) return "cannot rename " + tmp + ": " + std::strerror(errno);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return "cannot open folder " + dir.string() + ": " + std::strerror(errno);
  const bool dok = ::fsync(dfd) == 0;
  ::close(dfd);
  if (!dok) return "cannot fsync folder " + dir.string();
  return {};
}

PrintJournal read_journal(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file.string(), 0, "cannot open journal");
  std::ostringstream ss;
  ss << in.rdbuf();
  nlohmann::json o;
  try {
    o = nlohmann::json::parse(ss.str());
  } catch (const std::exception& e) {
    throw UserError(file.string(), 0, std::string("not a journal (JSON): ") + e.what());
  }
  if (!o.is_object()) throw UserError(file.string(), 0, "not a journal (no JSON object)");
  auto field = [&](const char* k) -> const nlohmann::json& {
    if (!o.contains(k)) throw UserError(file.string(), 0, std::string("field '") + k + "' missing");
    return o[k];
  };
  auto number = [&](const char* k) {
    const auto& v = field(k);
    if (!v.is_number()) throw UserError(file.string(), 0, std::string("field '") + k + "' is not a number");
    return v.get<double>();
  };
  auto count = [&](const char* k) {
    const auto& v = field(k);
    if (!v.is_number_unsigned()) throw UserError(file.string(), 0, std::string("field '") + k + "' is not a count");
    return v.get<std::size_t>();
  };
  auto text = [&](const char* k) {
    const auto& v = field(k);
    if (!v.is_string()) throw UserError(file.string(), 0, std::string("field '") + k + "' is not a string");
    return v.get<std::string>();
  };
  auto flag = [&](const char* k) {
    const auto& v = field(k);
    if (!v.is_boolean()) throw UserError(file.string(), 0, std::string("field '") + k + "' is not true/false");
    return v.get<bool>();
  };
  if (number("schema") != 1) throw UserError(file.string(), 0, "field 'schema': only 1 is known");
  PrintJournal j;
  j.gcode_file = text("gcode_file");
  j.file_bytes = count("file_bytes");
  const std::string h = text("file_hash");
  auto [p, ec] = std::from_chars(h.data(), h.data() + h.size(), j.file_hash);
  if (ec != std::errc() || p != h.data() + h.size()) throw UserError(file.string(), 0, "field 'file_hash' is not a number");
  j.printer = text("printer");
  const std::string st = text("status");
  bool known = false;
  for (const auto& [v, n] : kStatus)
    if (st == n) j.status = v, known = true;
  if (!known) throw UserError(file.string(), 0, "field 'status': '" + st + "' is not a job status");
  j.layer = count("layer");
  j.line = count("line");
  j.byte_offset = count("byte_offset");
  j.state.x = number("x_mm");
  j.state.y = number("y_mm");
  j.state.z = number("z_mm");
  j.state.e = number("e_mm");
  j.state.e_total = number("e_total_mm");
  j.state.absolute = flag("absolute");
  j.state.e_absolute = flag("e_absolute");
  j.state.feed_mm_min = number("feed_mm_min");
  j.state.nozzle_c = number("nozzle_c");
  j.state.bed_c = number("bed_c");
  j.state.fan = static_cast<int>(number("fan"));
  if (j.state.fan < 0 || j.state.fan > 255) throw UserError(file.string(), 0, "field 'fan' out of range [0, 255]");
  j.error = text("error");
  return j;
}

std::string resume_preamble(const PrintJournal& j, const PrinterProfile& profile) {
  const GcodeState& s = j.state;
  std::string g;
  g += "M140 S" + num(s.bed_c) + "\n";
  g += "M104 S" + num(s.nozzle_c) + "\n";
  if (s.bed_c > 0) g += "M190 S" + num(s.bed_c) + "\n";
  if (s.nozzle_c > 0) g += "M109 S" + num(s.nozzle_c) + "\n";
  g += "G90\n";
  if (profile.serial.dtr_reset) g += "G92 Z" + num(s.z) + "\n";  // the reset lost Z; the nozzle is where it stopped
  g += "G28 X Y\n";
  g += "M82\n";
  g += "G92 E" + num(s.e) + "\n";
  g += "G1 Z" + num(s.z) + " F600\n";
  g += "G1 X" + num(s.x) + " Y" + num(s.y) + " F3000\n";
  g += s.e_absolute ? "M82\n" : "M83\n";
  if (!s.absolute) g += "G91\n";
  if (s.feed_mm_min > 0) g += "G1 F" + num(s.feed_mm_min) + "\n";
  g += s.fan > 0 ? "M106 S" + std::to_string(s.fan) + "\n" : "M107\n";
  return g;
}

}  // namespace coverit::devices
