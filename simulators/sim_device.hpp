#pragma once
// A virtual cutter: a finite input buffer fed by the host, drained at motion speed by a
// protocol interpreter (HP-GL, GP-GL, GRBL), flow control and status replies as the
// profile says, optional faults drawn from a seed, and a recording of what the tool did.
// Time is passed in (step(now)), so the device runs in a server thread or in a test.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "devices/profile/cutter_profile.hpp"
#include "devices/protocol/toolpath.hpp"

namespace coverit::simulators {

using devices::CutterProfile;
using devices::PointMm;
using devices::PolylineMm;
using SimClock = std::chrono::steady_clock;

struct SimFaults {
  std::uint64_t seed = 1;
  double drop_probability = 0;        ///< each host byte is lost on the line with this probability
  bool ignore_flow_control = false;   ///< device never pushes back (no XOFF, ESC.B overstates, no USB NAK, GRBL RX half the size)
  std::optional<std::size_t> stall_after_bytes;       ///< stops reading, moving and answering after N bytes
  std::optional<std::size_t> disconnect_after_bytes;  ///< drops the link after N bytes
  double stall_s = 0;  ///< with stall_after_bytes: the stall ends after this long (real seconds); 0: it never ends
  /// Each reply byte (of an OA position, an "ok", a status) has one bit flipped with this
  /// probability, at most one byte per reply; flow-control bytes (XON/XOFF) are never changed.
  double corrupt_reply_probability = 0;
  /// Each reply is lost whole with this probability (flow-control bytes never are).
  double lose_reply_probability = 0;
  /// Called (from the device's thread, under its server's lock) once per fault as it
  /// happens: "drop", "corrupt_reply", "lose_reply", "stall", "disconnect".
  std::function<void(std::string_view kind)> on_fault;
  bool any() const {
    return drop_probability > 0 || ignore_flow_control || stall_after_bytes || disconnect_after_bytes || corrupt_reply_probability > 0 ||
           lose_reply_probability > 0;
  }
};

struct SimOptions {
  std::size_t buffer_bytes = 0;  ///< 0: the profile's
  double speed_factor = 1;       ///< motion runs this many times faster than the real machine
  int line_baud = 0;             ///< > 0: host bytes are taken at most this fast (10 bits per byte)
  bool backpressure = false;     ///< USB-like: takes bytes only while the buffer has room
  bool media_loaded = true;
  /// GRBL trailing knife: the blade's offset behind the holder axis, mm (absent: the
  /// profile's knife blade-offset-mm; 0: no knife model).
  std::optional<double> knife_offset_mm;
  /// Where the blade points (tip -> holder) before the first cut, degrees from +x. A real
  /// knife's is unknown; the planner's pre-cut orients it.
  double initial_blade_deg = 0;
  SimFaults faults;
};

struct SimStats {
  std::size_t received = 0;   ///< bytes that reached the device
  std::size_t dropped = 0;    ///< lost by the drop fault
  std::size_t overflows = 0;  ///< bytes that arrived with the buffer full (lost)
  std::size_t max_fill = 0;
  std::size_t commands = 0;
  std::size_t command_errors = 0;
  std::size_t xoffs_sent = 0;
  std::size_t replies_corrupted = 0;  ///< replies changed by the corrupt_reply fault
  std::size_t replies_lost = 0;       ///< by the lose_reply fault
  std::size_t stalls = 0;             ///< stall faults that began
};

/// Pen-down polylines in mm, in the order they were cut.
struct Recording {
  std::vector<PolylineMm> cuts;
  std::vector<PolylineMm> tip;  ///< GRBL drag knife: where the trailing blade tip went (holder pulls it like a tractrix)
  std::vector<int> tools;       ///< per polyline of `cuts`: the tool slot selected (GP-GL J, HP-GL SP; 1 on GRBL)
  std::string to_json() const;
  std::string to_svg(double width_mm, double height_mm) const;
};

/// What a protocol interpreter drives.
class SimMachine {
public:
  virtual ~SimMachine() = default;
  /// Moves the tool (mm) at the current speed, tool down or up; takes motion time.
  virtual void move_to(PointMm p, bool down) = 0;
  virtual void dwell(double seconds) = 0;
  virtual void reply(std::string_view bytes) = 0;
  virtual void set_speed(double mm_per_s) = 0;
  virtual PointMm position() const = 0;
  virtual bool tool_down() const = 0;
  virtual std::size_t fill() const = 0;
  virtual std::size_t capacity() const = 0;
  virtual std::size_t motions_queued() const = 0;
  virtual bool media_loaded() const = 0;
  virtual bool flow_control_ignored() const = 0;
  virtual void clear_buffer() = 0;
  virtual void set_hold(bool hold) = 0;
  virtual bool hold() const = 0;
  virtual const CutterProfile& profile() const = 0;
  virtual void count_error() = 0;
  /// The host selected tool holder / pen `slot`.
  virtual void select_tool(int slot) { (void)slot; }
};

class Interpreter {
public:
  virtual ~Interpreter() = default;
  /// A host byte as it arrives: true if the device handled it at once (never buffered).
  /// `pending` receives bytes that must be buffered after all (a held-back escape).
  virtual bool on_arrival(char c, SimMachine& m, std::string& pending) = 0;
  /// Whether the next command may be taken from the buffer now.
  virtual bool can_take(const SimMachine& m) const { return m.motions_queued() < static_cast<std::size_t>(std::max(1, m.profile().buffer.planner_blocks)); }
  /// Takes and runs one command from the front of buf; returns the bytes used (0: incomplete).
  virtual std::size_t take(std::string_view buf, SimMachine& m) = 0;
  /// A byte was lost because the buffer was full.
  virtual void on_overflow(SimMachine&) {}
};

std::unique_ptr<Interpreter> make_hpgl_interpreter();
std::unique_ptr<Interpreter> make_gpgl_interpreter();
std::unique_ptr<Interpreter> make_grbl_interpreter();
/// By the profile's protocol name; nullptr when none.
std::unique_ptr<Interpreter> make_interpreter(const std::string& protocol);

class SimDevice final : public SimMachine {
public:
  SimDevice(const CutterProfile& profile, SimOptions options);

  /// Host bytes that arrived at `now`.
  void receive(std::string_view bytes, SimClock::time_point now);
  /// Runs what is due at `now`.
  void step(SimClock::time_point now);
  /// Device -> host bytes produced since the last call.
  std::string take_output();
  /// How many bytes the device takes now (backpressure and the stall fault); SIZE_MAX: any.
  std::size_t accepts() const;
  bool idle() const { return buffer_.empty() && motions_.empty(); }
  bool disconnected() const { return disconnected_; }
  bool stalled() const { return stalled_; }
  const SimStats& stats() const { return stats_; }
  const Recording& recording() const { return rec_; }
  const SimOptions& options() const { return opt_; }

  // SimMachine
  void move_to(PointMm p, bool down) override;
  void dwell(double seconds) override;
  void reply(std::string_view bytes) override { out_ += reply_through_faults(bytes); }
  void set_speed(double mm_per_s) override { speed_ = mm_per_s > 0 ? mm_per_s : speed_; }
  PointMm position() const override { return pos_; }
  bool tool_down() const override { return down_; }
  std::size_t fill() const override { return buffer_.size(); }
  std::size_t capacity() const override { return capacity_; }
  std::size_t motions_queued() const override { return motions_.size(); }
  bool media_loaded() const override { return opt_.media_loaded; }
  bool flow_control_ignored() const override { return opt_.faults.ignore_flow_control; }
  void clear_buffer() override;
  void set_hold(bool h) override { hold_ = h; }
  bool hold() const override { return hold_; }
  const CutterProfile& profile() const override { return profile_; }
  void count_error() override { ++stats_.command_errors; }
  void select_tool(int slot) override { tool_ = slot; }

private:
  // Fault injection (SimFaults), kept apart from the device model.
  std::string reply_through_faults(std::string_view bytes);
  void begin_stall(SimClock::time_point now);
  bool stall_over(SimClock::time_point now);
  void fault(std::string_view kind) const {
    if (opt_.faults.on_fault) opt_.faults.on_fault(kind);
  }
  void update_xonxoff();
  void record(PointMm from, PointMm to, bool down);
  CutterProfile profile_;
  SimOptions opt_;
  std::unique_ptr<Interpreter> interp_;
  std::size_t capacity_ = 0;
  std::string buffer_;
  std::string out_;
  struct Motion {
    double seconds;
  };
  std::vector<Motion> motions_;  // front is running
  SimClock::time_point motion_end_{};
  bool motion_started_ = false;
  PointMm pos_{};
  bool down_ = false;
  double speed_ = 100;  // mm/s
  bool hold_ = false;
  bool xoff_ = false;
  bool stalled_ = false;
  SimClock::time_point stall_until_{};  // a timed stall (faults.stall_s > 0) ends then
  SimClock::time_point stall_began_{};
  std::string held_input_;  // host bytes that arrived with a timed stall beginning, taken when it ends
  bool disconnected_ = false;
  bool pen_polyline_open_ = false;
  PointMm tip_{};
  PointMm blade_{1, 0};  // unit, tip -> holder; kept while the tool is up
  bool tip_open_ = false;
  int tool_ = 1;
  std::mt19937_64 rng_;
  SimStats stats_;
  Recording rec_;
};

}  // namespace coverit::simulators
