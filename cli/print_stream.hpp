#pragma once
// The G-code half of `coverit print`: streams an existing .gcode file to a Marlin printer
// (a port, or sim:PROFILE on the in-process pty simulator), journals layer starts for
// resume, and resumes from a journal. The slicing half (3MF/STL -> G-code with
// PrusaSlicer) calls stream_gcode_file() with the G-code it produced.
#include <optional>
#include <string>

#include "cli/cli_common.hpp"

namespace coverit::cli {

struct StreamRequest {
  std::string gcode_file;    ///< the G-code to print
  std::string printer;       ///< PROFILE@PORT, or sim:PROFILE (PORT: /dev/ttyACM0, /dev/pts/N)
  std::string profiles_dir;  ///< folder of printer profiles (empty: the shipped ones)
  std::string journal;       ///< where to journal layer starts (empty: FILE.journal.json next to the G-code)
  std::string resume;        ///< a journal to resume from (its file must be gcode_file)
  double timeout_s = 72 * 3600;  ///< the whole job (s)
  double ok_timeout_s = 5;       ///< no answer this long: M105 nudge (s)
  double dead_timeout_s = 30;    ///< no answer this long: job interrupted (s)
  double sim_speed = 20;         ///< sim: motion and heating run this many times faster
  int sim_baud = 0;              ///< sim: pace the wire at this rate (0: the profile's baud)
  bool ping_pong = false;        ///< never window, even with ADVANCED_OK
  bool json = false;             ///< print one JSON object at the end
};

/// Runs the job; returns the exit code (0 done, 1 bad input, 3 device trouble or job not
/// done). Throws UserError for bad input (file, profile, journal).
int stream_gcode_file(const StreamRequest& request, const GlobalOptions& g);

}  // namespace coverit::cli
