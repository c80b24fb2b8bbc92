#pragma once
// The resume journal of a print: at every layer change the driver records where the
// layer starts in the file (byte offset, line), Z, absolute E, temperatures and fan, and
// replaces the journal atomically (write a temporary file, fsync, rename, fsync the
// folder), so a host crash or power cut leaves either the old or the new entry. A job
// found "printing" in its journal after a restart is *interrupted*: it never resumes by
// itself; resume_preamble() gives the G-code that continues it when the user asks.
#include <filesystem>
#include <string>

#include "devices/driver/gcode_program.hpp"
#include "devices/profile/printer_profile.hpp"

namespace coverit::devices {

enum class JournalStatus { Printing, Interrupted, Done, Failed, Cancelled };
std::string to_string(JournalStatus s);

struct PrintJournal {
  std::string gcode_file;       ///< absolute path of the G-code streamed
  std::size_t file_bytes = 0;   ///< its size
  std::uint64_t file_hash = 0;  ///< FNV-1a 64 of its bytes (resume refuses another file)
  std::string printer;          ///< profile id
  JournalStatus status = JournalStatus::Printing;
  std::size_t layer = 0;        ///< index of the layer (0-based) whose start is recorded
  std::size_t line = 0;         ///< index of the layer's first command in the program
  std::size_t byte_offset = 0;  ///< byte offset of that command's line in the file
  GcodeState state;             ///< the state before that command (Z, E, temperatures, fan, ...)
  std::string error;            ///< why the job stopped, when it did
};

/// Writes the journal atomically (tmp + fsync + rename + fsync of the folder). Returns
/// an error text, empty on success (a device job never throws for I/O trouble).
std::string write_journal(const std::filesystem::path& file, const PrintJournal& j);
/// Reads a journal; throws UserError "FILE: field ..." on anything malformed.
PrintJournal read_journal(const std::filesystem::path& file);

/// G-code that continues the print at the journal's layer on this printer: heat (bed and
/// nozzle, waiting), home X and Y only, restore the extruder position, move to Z, restore
/// extrusion mode, feed rate and fan. When the profile says opening the port resets the
/// printer, the Z position it lost is declared first (G92 Z), since Z cannot be homed
/// onto a print.
std::string resume_preamble(const PrintJournal& j, const PrinterProfile& profile);

}  // namespace coverit::devices
