#pragma once
// Cutter firmware profiles: firmware_profiles/cutters/*.xml read once into plain structs
// (schema: firmware_profiles/README.md). Loading is strict: an unknown element or
// attribute, a missing required one, or a value out of range is a UserError "FILE:LINE:".
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

/// How the host learns how full the device's input buffer is.
enum class FlowControl {
  None,        ///< nothing: the transport itself pushes back (USB bulk NAK) or the host trusts the buffer
  XonXoff,     ///< the device sends XOFF (0x13) when nearly full, XON (0x11) when it has room
  RtsCts,      ///< hardware handshake on the serial lines (kernel-handled)
  EscB,        ///< HPGL ESC.B: the device answers its free buffer space in bytes
  Enq,         ///< GP-GL ESC ENQ: status 0 ready, 1 moving, 2 no media, 3 paused
  GrblCount,   ///< GRBL character counting: bytes of lines not yet answered `ok` <= RX buffer
};

enum class Parity { None, Even, Odd };

struct UsbEndpoint {
  std::uint16_t vendor_id = 0;
  std::optional<std::uint16_t> product_id;  ///< absent: any product of the vendor whose name contains `product_match`
  std::string product_match;                ///< substring of the USB product string (when product_id is absent)
  int interface_number = 0;
  std::uint8_t endpoint_out = 0x01;
  std::uint8_t endpoint_in = 0x82;
  bool printer_class = false;  ///< USB printer class: also reachable as /dev/usb/lpN (file transport)
};

struct SerialSettings {
  int baud = 9600;
  int data_bits = 8;
  Parity parity = Parity::None;
  int stop_bits = 1;
  FlowControl flow = FlowControl::XonXoff;  ///< XonXoff, RtsCts or None
};

struct TcpSettings {
  std::string host;  ///< empty: the user gives it
  int port = 9100;
};

struct Range {
  double min = 0;
  double max = 0;
  double default_value = 0;
  std::string unit;  ///< speed: "cm/s", "mm/s", "mm/min", "level"; force: "g", "level"
  bool contains(double v) const { return v >= min && v <= max; }
};

struct Tool {
  std::string name;          ///< "knife", "pen", ...
  bool cuts = true;          ///< knife (true) or pen (false)
  int slot = 1;              ///< pen number (HPGL SP), tool holder (GP-GL J), ignored by GRBL
  double blade_offset_mm = 0;
};

struct DeviceBuffer {
  std::size_t bytes = 0;             ///< input buffer size
  FlowControl fill = FlowControl::None;  ///< how the host learns its fill
  std::size_t xoff_at = 0;           ///< XonXoff: fill at which the device sends XOFF
  std::size_t xon_at = 0;            ///< XonXoff: fill at which it sends XON again
  int planner_blocks = 0;            ///< GRBL: motion planner depth (for `Bf:`)
};

struct Quirks {
  bool swap_axes = false;          ///< the device's x is the sheet's y
  bool yx_order = false;           ///< coordinates are written y,x (GP-GL Silhouette)
  bool holds_last_command = false; ///< the last command runs only when the next arrives
  bool invert_y = false;           ///< the device's y grows the other way
};

/// GRBL machines: how the tool goes up and down.
struct GrblTool {
  bool z_axis = true;        ///< true: G0/G1 Z moves; false: spindle commands M3 S<force> / M5
  double z_up_mm = 3;
  double z_down_mm = -0.5;
  int dwell_ms = 0;          ///< G4 pause after the tool moves (servo settling)
};

struct CutterProfile {
  std::string id;        ///< file stem, the name users give (--device ID)
  std::string file;      ///< where it was loaded from
  std::string vendor;
  std::string model;
  std::string protocol;  ///< "hpgl", "gpgl", "grbl": the driver registry key
  std::optional<UsbEndpoint> usb;
  std::optional<SerialSettings> serial;
  std::optional<TcpSettings> tcp;
  double units_per_mm = 40;
  double width_mm = 0;   ///< cut area across the feed
  double length_mm = 0;  ///< cut area along the feed
  Range speed;
  Range force;
  std::vector<Tool> tools;
  DeviceBuffer buffer;
  std::string init;  ///< bytes sent before a job (escapes resolved)
  std::string end;   ///< bytes sent after a job
  Quirks quirks;
  GrblTool grbl;  ///< only for protocol "grbl"

  const Tool* find_tool(std::string_view name) const;
};

/// Reads one profile; throws UserError("FILE:LINE: what") on anything it does not accept.
CutterProfile load_cutter_profile(const std::filesystem::path& file);
/// Parses profile text (file names the source in errors).
CutterProfile parse_cutter_profile(std::string_view xml, const std::string& file);
/// Every *.xml in dir, sorted by id; throws on the first bad one.
std::vector<CutterProfile> load_cutter_profiles(const std::filesystem::path& dir);
/// The shipped profiles folder: $COVERIT_PROFILES/cutters if set, else the source tree's.
std::filesystem::path default_cutter_profile_dir();
/// The profile with this id in dir (UserError listing the known ids if none).
CutterProfile find_cutter_profile(const std::filesystem::path& dir, std::string_view id);

/// The sheet frame (mm; x across the cut width, y along the media) to the device's own
/// axes, as the profile's quirks say: invert-y counts y from the far end of the cut area,
/// then swap-axes makes the device's x the sheet's y. from_device_axes is the inverse.
/// Drivers map every point they send; simulators map back what they are sent.
PointMm to_device_axes(const CutterProfile& p, PointMm sheet);
PointMm from_device_axes(const CutterProfile& p, PointMm device);

std::string to_string(FlowControl f);
std::optional<FlowControl> parse_flow_control(std::string_view s);
/// "\x1b\x04", "\e", "\r", "\n", "\\" resolved; nullopt on a bad escape.
std::optional<std::string> unescape_bytes(std::string_view s);

}  // namespace coverit::devices
