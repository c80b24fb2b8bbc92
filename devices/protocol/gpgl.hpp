#pragma once
// GP-GL (Graphtec, Silhouette): commands end with ETX (0x03); ESC EOT initializes,
// ESC ENQ asks the status (reply "0" ready, "1" moving, "2" no media, "3" paused, each
// followed by ETX). M a,b moves, D a,b[,a,b...] draws; FX force, ! speed, FC blade offset,
// J tool holder, FN orientation, TB, H home, FG firmware query. Whether a,b is x,y or y,x
// is the driver's (profile quirk yx-order); the codec writes what it is given.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices::gpgl {

inline constexpr char kEtx = 0x03;
inline constexpr char kEsc = 0x1b;

enum class Op { Init, Status, Home, Move, Draw, Speed, Force, BladeOffset, Tool, Orientation, TB, Firmware };

struct Command {
  Op op = Op::Init;
  std::vector<long> args;  ///< Move/Draw: coordinate pairs in device units, in wire order
  bool operator==(const Command&) const = default;
};

std::string encode(const Command& c);
std::string encode(const std::vector<Command>& cs);

enum class Status { Ready = 0, Moving = 1, NoMedia = 2, Paused = 3 };
std::string to_string(Status s);

struct Event {
  enum class Kind { Status, Text };
  Kind kind = Kind::Text;
  Status status = Status::Ready;
  std::string text;  ///< the reply without ETX (Status: the digit)
  bool operator==(const Event&) const = default;
};

/// Splits device output at ETX; one-character "0".."3" replies become Status events,
/// anything else Text (FG firmware string, TB answers). Malformed (over 256 bytes
/// without ETX) comes out as Text and is the caller's to reject.
class ReplyDecoder {
public:
  std::vector<Event> feed(std::string_view bytes);

private:
  std::string line_;
};

// Device side --------------------------------------------------------------------------
struct Parsed {
  enum class Status { Incomplete, Ok, Error };
  Status status = Status::Incomplete;
  std::size_t consumed = 0;
  Command command;
  std::string error;
};
/// One command from the front of buf: ESC x (2 bytes) or text up to ETX.
Parsed parse_command(std::string_view buf);

}  // namespace coverit::devices::gpgl
