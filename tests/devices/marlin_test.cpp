// The Marlin codec (line numbers, checksums, replies), the G-code program model (layers,
// state) and the resume journal (atomic write, strict read, preamble).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/error.hpp"
#include "devices/driver/gcode_program.hpp"
#include "devices/driver/print_journal.hpp"
#include "devices/protocol/marlin.hpp"

using namespace coverit;
using namespace coverit::devices;
namespace mp = coverit::devices::marlin;

TEST(MarlinCodec, NumberedLineCarriesTheXorOfItsBytes) {
  const std::string l = mp::numbered_line(12, "G1 X10 Y20");
  ASSERT_EQ(l.back(), '\n');
  const auto star = l.find('*');
  ASSERT_NE(star, std::string::npos);
  EXPECT_EQ(l.substr(0, star), "N12 G1 X10 Y20");
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < star; ++i) x ^= static_cast<std::uint8_t>(l[i]);
  EXPECT_EQ(std::stoi(l.substr(star + 1)), x);
  // The classic host handshake line: "N0 M110 N0*125".
  EXPECT_EQ(mp::numbered_line(0, "M110 N0"), "N0 M110 N0*125\n");
}

TEST(MarlinCodec, StripsComments) {
  EXPECT_EQ(mp::strip_comment("G1 X1 ; move"), "G1 X1");
  EXPECT_EQ(mp::strip_comment("  ;LAYER_CHANGE"), "");
  EXPECT_EQ(mp::strip_comment("G1 (inline) X2"), "G1  X2");
  EXPECT_EQ(mp::strip_comment("M104 S200\r"), "M104 S200");
}

TEST(MarlinCodec, OkForms) {
  auto r = mp::parse_reply("ok");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].kind, mp::ReplyKind::Ok);
  EXPECT_FALSE(r[0].line);
  r = mp::parse_reply("ok N1234 P15 B3\r");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].kind, mp::ReplyKind::Ok);
  EXPECT_EQ(r[0].line, 1234);
  EXPECT_EQ(r[0].planner_free, 15);
  EXPECT_EQ(r[0].buffer_free, 3);
}

TEST(MarlinCodec, TemperatureWithOkGluedToEitherEnd) {
  auto r = mp::parse_reply("ok T:210.5 /215.0 B:59.8 /60.0 @:127 B@:0");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].kind, mp::ReplyKind::Ok);
  EXPECT_FALSE(r[0].buffer_free);  // "B:59.8" is the bed, not ADVANCED_OK's B
  ASSERT_EQ(r[1].kind, mp::ReplyKind::Temperatures);
  ASSERT_EQ(r[1].temperatures.size(), 2u);
  EXPECT_EQ(r[1].temperatures[0].sensor, "T");
  EXPECT_DOUBLE_EQ(r[1].temperatures[0].current, 210.5);
  EXPECT_DOUBLE_EQ(*r[1].temperatures[0].target, 215.0);
  EXPECT_EQ(r[1].temperatures[1].sensor, "B");
  EXPECT_DOUBLE_EQ(*r[1].temperatures[1].target, 60.0);

  r = mp::parse_reply(" T:190.1 /200.0 B:60.0 /60.0 @:0 B@:0 W:?ok");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].kind, mp::ReplyKind::Temperatures);
  EXPECT_DOUBLE_EQ(r[0].temperatures[0].current, 190.1);
  EXPECT_EQ(r[1].kind, mp::ReplyKind::Ok);

  r = mp::parse_reply("T:20.00 /0.00 B:21.00 /0.00 T0:20.00 /0.00 @:0 B@:0");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].temperatures.size(), 3u);  // T, B, T0; @ and B@ are heater power
}

TEST(MarlinCodec, ResendBusyWaitStartErrorEcho) {
  auto one = [](std::string_view l) {
    auto r = mp::parse_reply(l);
    EXPECT_EQ(r.size(), 1u) << l;
    return r.empty() ? mp::Reply{} : r[0];
  };
  auto r = one("Resend: 42");
  EXPECT_EQ(r.kind, mp::ReplyKind::Resend);
  EXPECT_EQ(r.line, 42);
  r = one("rs N17");
  EXPECT_EQ(r.kind, mp::ReplyKind::Resend);
  EXPECT_EQ(r.line, 17);
  EXPECT_EQ(one("echo:busy: processing").kind, mp::ReplyKind::Busy);
  EXPECT_EQ(one("echo:busy: processing").text, "processing");
  EXPECT_EQ(one("busy: paused for user").kind, mp::ReplyKind::Busy);
  EXPECT_EQ(one("wait").kind, mp::ReplyKind::Wait);
  EXPECT_EQ(one("start").kind, mp::ReplyKind::Start);
  r = one("Error:" + std::string(mp::kErrChecksum) + "41");
  EXPECT_EQ(r.kind, mp::ReplyKind::Error);
  EXPECT_EQ(r.line, 41);
  r = one("Error:" + std::string(mp::kErrLineNo) + "7");
  EXPECT_EQ(r.line, 7);
  EXPECT_EQ(r.text, "Line Number is not Last Line Number+1, Last Line: 7");
  r = one("Error:Printer halted. kill() called!");
  EXPECT_EQ(r.kind, mp::ReplyKind::Error);
  EXPECT_FALSE(r.line);
  r = one("echo:Unknown command: \"G123\"");
  EXPECT_EQ(r.kind, mp::ReplyKind::Echo);
  EXPECT_EQ(r.text, "Unknown command: \"G123\"");
  EXPECT_EQ(one("garbage").kind, mp::ReplyKind::Other);
}

TEST(MarlinCodec, M115FirmwareAndCapabilities) {
  auto r = mp::parse_reply(
      "FIRMWARE_NAME:Marlin 2.1.2.1 (Feb  1 2023 12:00:00) SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin PROTOCOL_VERSION:1.0 "
      "MACHINE_TYPE:Ender-3 EXTRUDER_COUNT:1");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].kind, mp::ReplyKind::Firmware);
  EXPECT_EQ(r[0].text, "Marlin 2.1.2.1 (Feb  1 2023 12:00:00)");
  r = mp::parse_reply("Cap:AUTOREPORT_TEMP:1");
  EXPECT_EQ(r[0].kind, mp::ReplyKind::Capability);
  EXPECT_EQ(r[0].text, "AUTOREPORT_TEMP");
  EXPECT_TRUE(r[0].enabled);
  EXPECT_FALSE(mp::parse_reply("Cap:EEPROM:0")[0].enabled);
}

TEST(MarlinCodec, DecoderSplitsAStreamAnywhere) {
  mp::ReplyDecoder d;
  const std::string stream = "ok N1 P15 B3\nResend: 2\nok\n T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0\n";
  std::vector<mp::Reply> all;
  for (char c : stream)
    for (auto& r : d.feed(std::string_view(&c, 1))) all.push_back(r);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].line, 1);
  EXPECT_EQ(all[1].kind, mp::ReplyKind::Resend);
  EXPECT_EQ(all[2].kind, mp::ReplyKind::Ok);
  EXPECT_EQ(all[3].kind, mp::ReplyKind::Temperatures);
  EXPECT_TRUE(d.partial().empty());
}

TEST(GcodeProgram, LayersFromPrusaSlicerMarksWithStateBefore) {
  const std::string g =
      "; generated\nM140 S60\nM104 S215\nG90\nM83\nG28\n;LAYER_CHANGE\n;Z:0.2\nG1 Z0.2 F720\nG1 X10 Y10 E1.5 F1200\n"
      "M106 S128\n;LAYER_CHANGE\n;Z:0.4\nG1 Z0.4\nG1 X20 E2\n";
  const GcodeProgram p = parse_gcode(g, "t.gcode");
  ASSERT_EQ(p.lines.size(), 10u);
  ASSERT_EQ(p.layers.size(), 2u);
  EXPECT_EQ(p.lines[p.layers[0].line].command, "G1 Z0.2 F720");
  EXPECT_EQ(p.lines[p.layers[0].line].offset, g.find("G1 Z0.2"));
  EXPECT_EQ(p.lines[p.layers[1].line].offset, g.find("G1 Z0.4"));
  const GcodeState& s = p.layers[1].before;
  EXPECT_DOUBLE_EQ(s.z, 0.2);
  EXPECT_DOUBLE_EQ(s.x, 10);
  EXPECT_DOUBLE_EQ(s.e, 1.5);  // relative E (M83) accumulates
  EXPECT_FALSE(s.e_absolute);
  EXPECT_EQ(s.fan, 128);
  EXPECT_DOUBLE_EQ(s.nozzle_c, 215);
  EXPECT_DOUBLE_EQ(s.bed_c, 60);
  EXPECT_DOUBLE_EQ(s.feed_mm_min, 1200);
}

TEST(GcodeProgram, LayersFromRisingZWithoutMarks) {
  const GcodeProgram p = parse_gcode("G28\nG1 Z0.3\nG1 X5 E1\nG1 Z0.6\nG1 X6 E2\nG1 Z0.5\nG1 Z0.9\n", "z.gcode");
  ASSERT_EQ(p.layers.size(), 3u);  // 0.3, 0.6, 0.9 (the dip to 0.5 is not a layer)
  EXPECT_EQ(p.lines[p.layers[2].line].command, "G1 Z0.9");
  EXPECT_DOUBLE_EQ(p.layers[1].before.e, 1);
}

TEST(GcodeProgram, BadInputNamesFileAndLine) {
  try {
    parse_gcode("G28\nG1 X1*12\n", "bad.gcode");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("bad.gcode:2:"), std::string::npos);
  }
  EXPECT_THROW(parse_gcode(std::string("G28\nG1\0X\n", 9), "nul.gcode"), UserError);
  EXPECT_THROW(parse_gcode("G1 X1 " + std::string(100, '1') + "\n", "long.gcode"), UserError);
  // Line numbers written by another host are dropped, not sent twice.
  EXPECT_EQ(parse_gcode("N5 G1 X1\n", "n.gcode").lines[0].command, "G1 X1");
}

TEST(PrintJournal, AtomicWriteReadBackAndStrictRead) {
  const auto dir = std::filesystem::temp_directory_path() / ("coverit_journal_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  PrintJournal j;
  j.gcode_file = "/tmp/x.gcode";
  j.file_bytes = 1234;
  j.file_hash = 0xfedcba9876543210ull;
  j.printer = "prusa-mk3s";
  j.layer = 7;
  j.line = 420;
  j.byte_offset = 9876;
  j.state.z = 1.6;
  j.state.e = 123.456;
  j.state.nozzle_c = 215;
  j.state.bed_c = 60;
  j.state.fan = 255;
  j.state.e_absolute = false;
  const auto f = dir / "j.json";
  ASSERT_EQ(write_journal(f, j), "");
  EXPECT_FALSE(std::filesystem::exists(dir / "j.json.tmp"));
  const PrintJournal back = read_journal(f);
  EXPECT_EQ(back.file_hash, j.file_hash);
  EXPECT_EQ(back.line, 420u);
  EXPECT_EQ(back.byte_offset, 9876u);
  EXPECT_DOUBLE_EQ(back.state.z, 1.6);
  EXPECT_DOUBLE_EQ(back.state.e, 123.456);
  EXPECT_FALSE(back.state.e_absolute);
  EXPECT_EQ(back.status, JournalStatus::Printing);
  {
    std::ofstream o(dir / "bad.json");
    o << R"({"schema":1,"gcode_file":"x"})";
  }
  try {
    read_journal(dir / "bad.json");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("file_bytes"), std::string::npos) << e.what();
  }
  EXPECT_NE(write_journal(dir / "no" / "such" / "dir.json", j), "");  // status, not an exception
  std::filesystem::remove_all(dir);
}

TEST(PrintJournal, PreambleHeatsHomesXYRestoresEAndZ) {
  PrintJournal j;
  j.state.z = 2.4;
  j.state.e = 55.5;
  j.state.x = 100;
  j.state.y = 80;
  j.state.nozzle_c = 210;
  j.state.bed_c = 60;
  j.state.fan = 200;
  j.state.feed_mm_min = 1800;
  PrinterProfile p;
  p.serial.dtr_reset = true;
  const std::string g = resume_preamble(j, p);
  auto at = [&](const std::string& s) { return g.find(s); };
  ASSERT_NE(at("M190 S60\n"), std::string::npos);
  ASSERT_NE(at("M109 S210\n"), std::string::npos);
  ASSERT_NE(at("G28 X Y\n"), std::string::npos);
  EXPECT_EQ(g.find("G28\n"), std::string::npos);  // never homes Z onto the print
  ASSERT_NE(at("G92 E55.5\n"), std::string::npos);
  ASSERT_NE(at("G1 Z2.4"), std::string::npos);
  ASSERT_NE(at("G92 Z2.4\n"), std::string::npos);  // the reset lost Z
  EXPECT_LT(at("M109"), at("G28 X Y"));
  EXPECT_LT(at("G28 X Y"), at("G1 Z2.4"));
  EXPECT_NE(at("M106 S200\n"), std::string::npos);
  EXPECT_NE(at("G1 F1800\n"), std::string::npos);
  p.serial.dtr_reset = false;
  EXPECT_EQ(resume_preamble(j, p).find("G92 Z"), std::string::npos);
}
