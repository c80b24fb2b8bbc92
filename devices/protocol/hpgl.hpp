#pragma once
// HP-GL, the cutter subset: IN SP VS FS PU PD PA PR OS OE OA OH and the device-control
// escapes ESC.B (free buffer bytes), ESC.O (extended status), ESC.E (extended error).
// Pure: commands in, bytes out (encode); bytes in, events out (ReplyDecoder on the host
// side, parse_command on the device side, used by the simulator).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices::hpgl {

enum class Op { IN, SP, VS, FS, PU, PD, PA, PR, OS, OE, OA, OH, EscB, EscO, EscE };

struct Command {
  Op op = Op::IN;
  std::vector<long> args;  ///< PU/PD/PA/PR: x,y pairs in device units; SP/VS/FS: one value
  bool operator==(const Command&) const = default;
};

/// "PD10,20,30,40;" etc.; ESC.B is "\x1b.B" (no terminator).
std::string encode(const Command& c);
std::string encode(const std::vector<Command>& cs);
std::string_view mnemonic(Op op);

Command pen_up(DevicePoint p);
Command pen_down(const std::vector<DevicePoint>& pts);

// Host side: replies -------------------------------------------------------------------
inline constexpr char kXon = 0x11;
inline constexpr char kXoff = 0x13;

struct Event {
  enum class Kind { Xon, Xoff, Reply };
  Kind kind = Kind::Reply;
  std::string text;  ///< Reply: the line without its CR terminator
  bool operator==(const Event&) const = default;
};

/// Splits device output into XON/XOFF and CR-terminated replies (LF ignored). A reply
/// longer than 256 bytes without a terminator is cut and returned as is (the caller's
/// parse_* then rejects it).
class ReplyDecoder {
public:
  std::vector<Event> feed(std::string_view bytes);

private:
  std::string line_;
};

/// A single integer reply (ESC.B, ESC.E, ESC.O, OE, OS).
std::optional<long> parse_number(std::string_view reply);
struct Position {
  long x = 0;
  long y = 0;
  int pen = 0;  ///< 0 up, 1 down
};
/// OA / OH reply "x,y,pen" (OH: "x1,y1,x2,y2" -> pen 0 and the first corner).
std::optional<Position> parse_position(std::string_view reply);
/// Text for an OE error number (1..7) and an ESC.E number (10..17).
std::string error_text(long number);

// Device side: parse what the host sent --------------------------------------------------
struct Parsed {
  enum class Status { Incomplete, Ok, Error };
  Status status = Status::Incomplete;
  std::size_t consumed = 0;  ///< bytes used (Ok and Error)
  Command command;
  int error = 0;             ///< HP-GL error number: 1 unknown instruction, 2 wrong count, 3 bad parameter
};
/// One instruction from the front of buf (leading whitespace and stray ';' skipped);
/// ESC.x device-control sequences are parsed too (3 bytes).
Parsed parse_command(std::string_view buf);

}  // namespace coverit::devices::hpgl
