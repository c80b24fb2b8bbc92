#pragma once
// GRBL 1.1: G-code lines ("G21", "G90", "G0 X.. Y..", "G1 X.. Y.. F..", Z or M3/M5 for the
// tool), answered one `ok` or `error:N` per line; realtime bytes '?' (status report
// "<Idle|MPos:x,y,z|Bf:blocks,bytes|...>"), '!' hold, '~' resume, 0x18 soft reset.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace coverit::devices::grbl {

inline constexpr char kStatusQuery = '?';
inline constexpr char kFeedHold = '!';
inline constexpr char kCycleStart = '~';
inline constexpr char kSoftReset = 0x18;

/// A G-code word line. Coordinates in mm (GRBL works in mm after G21), written with at
/// most 3 decimals, locale-independently.
struct Line {
  std::string code;  ///< "G0", "G1", "M3", "G4", "G21", ...
  std::optional<double> x, y, z, f, s, p;
  bool operator==(const Line&) const = default;
};

/// "G1 X1.5 Y2 F600\n"
std::string encode(const Line& l);

struct Status {
  std::string state;  ///< Idle, Run, Hold, Alarm, ...
  double x = 0, y = 0, z = 0;
  std::optional<int> planner_free;  ///< Bf: first value (free planner blocks)
  std::optional<int> rx_free;       ///< Bf: second value (free RX bytes)
};

struct Event {
  enum class Kind { Ok, Error, Alarm, Status, Welcome, Message, Malformed };
  Kind kind = Kind::Malformed;
  int code = 0;  ///< error:N / ALARM:N
  Status status;
  std::string text;  ///< the whole line
};

/// Lines ending in LF (CR dropped) to events.
class ReplyDecoder {
public:
  std::vector<Event> feed(std::string_view bytes);

private:
  std::string line_;
};

Event parse_reply(std::string_view line);
std::string error_text(int code);
std::string alarm_text(int code);

// Device side ---------------------------------------------------------------------------
struct Parsed {
  bool ok = false;
  int error = 0;  ///< GRBL error code when !ok (1: expected command letter, 2: bad number, 20: unsupported)
  Line line;
  bool empty = false;  ///< blank or comment-only line
};
/// One line without its terminator.
Parsed parse_line(std::string_view text);

}  // namespace coverit::devices::grbl
