#pragma once
// Marlin serial protocol, as a pure codec (bytes in, messages out; no I/O, no clock).
// Host -> printer: "N<n> <command>*<checksum>\n", the checksum the XOR of every byte
// before '*'. Printer -> host: one message per line, parsed by parse_marlin_reply; a
// temperature report with an "ok" glued to its start or end yields both messages.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace coverit::devices::marlin {

// The firmware's own texts (Marlin language.h), so host and simulator agree byte for byte.
inline constexpr std::string_view kErrLineNo = "Line Number is not Last Line Number+1, Last Line: ";
inline constexpr std::string_view kErrChecksum = "checksum mismatch, Last Line: ";
inline constexpr std::string_view kErrNoChecksum = "No Checksum with line number, Last Line: ";
inline constexpr std::string_view kErrKilled = "Printer halted. kill() called!";
inline constexpr std::string_view kErrStopped = "Printer stopped due to errors. Fix the error and use M999 to restart. (Temperature is reset. Set it after restarting)";
inline constexpr std::string_view kUnknownCommand = "Unknown command: \"";
inline constexpr std::string_view kBusyProcessing = "busy: processing";

/// XOR of the bytes.
std::uint8_t checksum(std::string_view s);
/// "N<n> <command>*<checksum>\n".
std::string numbered_line(long n, std::string_view command);
/// The command part of a G-code file line: comments (';' to the end, "( ... )") removed,
/// spaces trimmed. Empty for blank and comment-only lines.
std::string strip_comment(std::string_view line);

struct Temperature {
  std::string sensor;  ///< "T", "T0", "B", "C" (chamber), "P" (probe)
  double current = 0;  ///< °C
  std::optional<double> target;  ///< °C, when reported as "/target"
};

enum class ReplyKind {
  Ok,           ///< "ok" (with ADVANCED_OK: line, planner_free, buffer_free)
  Resend,       ///< "Resend: N" / "rs N": resend from line N
  Busy,         ///< "echo:busy: processing" and other busy states
  Wait,         ///< "wait": the firmware's queue ran empty
  Temperatures, ///< "T:210.0 /210.0 B:60.0 /60.0 @:0 B@:0"
  Echo,         ///< "echo:..." (text)
  Error,        ///< "Error:..." (text; error_line when it names the last line)
  Start,        ///< "start": the firmware just booted (a reset)
  Firmware,     ///< M115 "FIRMWARE_NAME:..." (text: the name, fields in text too)
  Capability,   ///< M115 "Cap:NAME:0|1"
  Other,        ///< anything else (text)
};

struct Reply {
  ReplyKind kind = ReplyKind::Other;
  std::string text;                ///< Echo/Error/Other: the text after the prefix; Firmware: the firmware name; Capability: the name; Busy: the state
  std::optional<long> line;        ///< Ok: N (ADVANCED_OK); Resend: the line to send next; Error: "Last Line"
  std::optional<int> planner_free; ///< Ok: P (ADVANCED_OK)
  std::optional<int> buffer_free;  ///< Ok: B (ADVANCED_OK)
  bool enabled = false;            ///< Capability: its value is 1
  std::vector<Temperature> temperatures;  ///< Temperatures
};

/// One reply line (without "\n", "\r" tolerated) to its messages, in the order they occur.
std::vector<Reply> parse_reply(std::string_view line);
/// "FIRMWARE_NAME:Marlin 2.1.2 (...) SOURCE_CODE_URL:... PROTOCOL_VERSION:1.0" -> "Marlin 2.1.2 (...)".
std::string firmware_field(std::string_view m115_line, std::string_view key);

/// Splits a byte stream into reply lines.
class ReplyDecoder {
public:
  /// Feeds bytes; returns the messages of every line completed by them.
  std::vector<Reply> feed(std::string_view bytes);
  /// Bytes of the unfinished line.
  const std::string& partial() const { return partial_; }
  void reset() { partial_.clear(); }

private:
  std::string partial_;
};

}  // namespace coverit::devices::marlin
