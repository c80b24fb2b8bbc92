// Every shipped cutter profile loads; every malformed one in the corpus fails with its
// file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/common/error.hpp"
#include "devices/profile/cutter_profile.hpp"

using namespace coverit;
using namespace coverit::devices;

namespace {
std::filesystem::path src() { return COVERIT_TEST_SOURCE_DIR; }
}  // namespace

TEST(CutterProfiles, EveryShippedProfileLoads) {
  const auto all = load_cutter_profiles(src() / "firmware_profiles" / "cutters");
  ASSERT_GE(all.size(), 7u);
  for (const CutterProfile& p : all) {
    SCOPED_TRACE(p.id);
    EXPECT_FALSE(p.vendor.empty());
    EXPECT_TRUE(p.protocol == "hpgl" || p.protocol == "gpgl" || p.protocol == "grbl");
    EXPECT_GT(p.units_per_mm, 0);
    EXPECT_FALSE(p.tools.empty());
    EXPECT_GT(p.buffer.bytes, 0u);
  }
  for (const char* id : {"silhouette-cameo-3", "silhouette-cameo-4", "silhouette-portrait-3", "graphtec-ce6000-hpgl",
                         "graphtec-ce6000-gpgl", "roland-gs-24", "generic-hpgl-serial", "grbl-drag-knife"}) {
    EXPECT_TRUE(std::any_of(all.begin(), all.end(), [&](const CutterProfile& p) { return p.id == id; })) << id;
  }
}

TEST(CutterProfiles, FactsOfTheListedDevices) {
  const auto dir = src() / "firmware_profiles" / "cutters";
  const auto cameo3 = find_cutter_profile(dir, "silhouette-cameo-3");
  ASSERT_TRUE(cameo3.usb);
  EXPECT_EQ(cameo3.usb->vendor_id, 0x0b4d);
  EXPECT_EQ(cameo3.usb->product_id, 0x112f);
  EXPECT_EQ(cameo3.usb->endpoint_out, 0x01);
  EXPECT_EQ(cameo3.usb->endpoint_in, 0x82);
  EXPECT_EQ(cameo3.units_per_mm, 20);
  EXPECT_TRUE(cameo3.quirks.yx_order);
  EXPECT_EQ(cameo3.init, std::string("\x1b\x04"));
  EXPECT_EQ(find_cutter_profile(dir, "silhouette-cameo-4").usb->product_id, 0x1137);
  EXPECT_EQ(find_cutter_profile(dir, "silhouette-portrait-3").usb->product_id, 0x113a);

  const auto hp = find_cutter_profile(dir, "generic-hpgl-serial");
  ASSERT_TRUE(hp.serial);
  EXPECT_EQ(hp.serial->baud, 9600);
  EXPECT_EQ(hp.serial->data_bits, 8);
  EXPECT_EQ(hp.serial->parity, Parity::None);
  EXPECT_EQ(hp.serial->stop_bits, 1);
  EXPECT_EQ(hp.serial->flow, FlowControl::XonXoff);
  EXPECT_EQ(hp.units_per_mm, 40);  // 1016 per inch
  EXPECT_NEAR(hp.units_per_mm * 25.4, 1016, 1e-9);
  EXPECT_EQ(hp.buffer.fill, FlowControl::XonXoff);

  const auto grbl = find_cutter_profile(dir, "grbl-drag-knife");
  EXPECT_EQ(grbl.serial->baud, 115200);
  EXPECT_EQ(grbl.buffer.bytes, 128u);
  EXPECT_EQ(grbl.buffer.fill, FlowControl::GrblCount);
  EXPECT_EQ(grbl.init, "G21\nG90\n");
  EXPECT_GT(grbl.find_tool("knife")->blade_offset_mm, 0);

  const auto roland = find_cutter_profile(dir, "roland-gs-24");
  EXPECT_TRUE(roland.usb->printer_class);
  EXPECT_EQ(roland.force.unit, "g");
  EXPECT_EQ(find_cutter_profile(dir, "graphtec-ce6000-gpgl").units_per_mm, 10);
}

TEST(CutterProfiles, UnknownIdListsTheKnownOnes) {
  try {
    find_cutter_profile(src() / "firmware_profiles" / "cutters", "no-such-cutter");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("generic-hpgl-serial"), std::string::npos) << e.what();
  }
}

TEST(CutterProfiles, EveryMalformedProfileGivesFileAndLine) {
  const auto dir = src() / "tests" / "devices" / "profiles_bad";
  int checked = 0;
  const std::regex expect_re("<!-- expect-line: ([0-9]+) expect: (.*) -->");
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".xml") continue;
    SCOPED_TRACE(e.path().filename().string());
    std::ifstream in(e.path());
    std::string first;
    std::getline(in, first);
    std::smatch m;
    ASSERT_TRUE(std::regex_match(first, m, expect_re)) << "corpus file lacks its expect comment";
    const std::size_t line = std::stoul(m[1]);
    const std::string what = m[2];
    try {
      load_cutter_profile(e.path());
      ADD_FAILURE() << "loaded a malformed profile";
    } catch (const UserError& err) {
      const std::string msg = err.what();
      EXPECT_EQ(err.file(), e.path().string());
      EXPECT_EQ(err.line(), line) << msg;
      EXPECT_NE(msg.find(e.path().string() + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(CutterProfiles, Unescape) {
  EXPECT_EQ(unescape_bytes("\\e\\x04IN;\\r\\n\\\\"), std::string("\x1b\x04IN;\r\n\\"));
  EXPECT_FALSE(unescape_bytes("\\x4"));
  EXPECT_FALSE(unescape_bytes("\\xg0"));
  EXPECT_FALSE(unescape_bytes("abc\\"));
}

// ---- Printer profiles (firmware_profiles/printers) ----
#include "devices/profile/printer_profile.hpp"

TEST(PrinterProfiles, EveryShippedProfileLoads) {
  const auto all = load_printer_profiles(src() / "firmware_profiles" / "printers");
  ASSERT_GE(all.size(), 3u);
  for (const PrinterProfile& p : all) {
    SCOPED_TRACE(p.id);
    EXPECT_FALSE(p.vendor.empty());
    EXPECT_TRUE(p.serial.baud == 115200 || p.serial.baud == 250000);
    EXPECT_GT(p.bed.width_mm, 100);
    EXPECT_GE(p.firmware.rx_buffer_bytes, 64);
    EXPECT_GE(p.firmware.command_buffer, 1);
    EXPECT_FALSE(p.start_gcode.empty());
    EXPECT_FALSE(p.end_gcode.empty());
    ASSERT_NE(p.find_material("pla"), nullptr);
    for (const PrinterMaterial& m : p.materials) {
      EXPECT_LE(m.layer_height_mm, 0.8 * p.extruder.nozzle_mm);
      EXPECT_LE(m.nozzle_c, p.extruder.max_temp_c);
      EXPECT_LE(m.bed_c, p.bed.max_temp_c);
    }
  }
  for (const char* id : {"prusa-mk3s", "creality-ender3", "generic-marlin2"})
    EXPECT_TRUE(std::any_of(all.begin(), all.end(), [&](const PrinterProfile& p) { return p.id == id; })) << id;
}

TEST(PrinterProfiles, FactsOfTheListedPrinters) {
  const auto dir = src() / "firmware_profiles" / "printers";
  const auto mk3s = find_printer_profile(dir, "prusa-mk3s");
  EXPECT_EQ(mk3s.bed.width_mm, 250);
  EXPECT_EQ(mk3s.bed.depth_mm, 210);
  EXPECT_EQ(mk3s.bed.height_mm, 210);
  EXPECT_EQ(mk3s.serial.baud, 115200);
  EXPECT_TRUE(mk3s.serial.dtr_reset);
  EXPECT_FALSE(mk3s.firmware.advanced_ok);
  EXPECT_TRUE(mk3s.firmware.ok_after_resend);
  EXPECT_EQ(mk3s.firmware.rx_buffer_bytes, 128);
  EXPECT_EQ(mk3s.extruder.filament_mm, 1.75);
  EXPECT_EQ(mk3s.find_material("petg")->bed_c, 90);
  const auto ender = find_printer_profile(dir, "creality-ender3");
  EXPECT_EQ(ender.bed.width_mm, 220);
  EXPECT_EQ(ender.bed.height_mm, 250);
  EXPECT_EQ(ender.firmware.command_buffer, 4);
  const auto m2 = find_printer_profile(dir, "generic-marlin2");
  EXPECT_EQ(m2.serial.baud, 250000);
  EXPECT_TRUE(m2.firmware.advanced_ok);
  EXPECT_TRUE(m2.firmware.emergency_parser);
  EXPECT_FALSE(m2.firmware.ok_after_resend);
  EXPECT_NE(std::find(m2.firmware.capabilities.begin(), m2.firmware.capabilities.end(), "AUTOREPORT_TEMP"), m2.firmware.capabilities.end());
  EXPECT_NE(m2.start_gcode.find("G28\n"), std::string::npos);  // indentation trimmed, one command a line
  // USB ids (detection, udev rules): Prusa Research's Einsy board, the Ender's CH340, and
  // several boards for the generic Marlin 2 profile.
  ASSERT_EQ(mk3s.usb.size(), 1u);
  EXPECT_EQ(mk3s.usb[0].vendor_id, 0x2c99);
  EXPECT_EQ(mk3s.usb[0].product_id, 0x0002);
  ASSERT_EQ(ender.usb.size(), 1u);
  EXPECT_EQ(ender.usb[0].vendor_id, 0x1a86);
  EXPECT_EQ(ender.usb[0].product_id, 0x7523);
  EXPECT_GE(m2.usb.size(), 2u);
}

TEST(PrinterProfiles, UnknownIdListsTheKnownOnes) {
  try {
    find_printer_profile(src() / "firmware_profiles" / "printers", "no-such-printer");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("prusa-mk3s"), std::string::npos) << e.what();
  }
}

TEST(PrinterProfiles, EveryMalformedProfileGivesFileAndLine) {
  const auto dir = src() / "tests" / "devices" / "printer_profiles_bad";
  int checked = 0;
  const std::regex expect_re("<!-- expect-line: ([0-9]+) expect: (.*) -->");
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".xml") continue;
    SCOPED_TRACE(e.path().filename().string());
    std::ifstream in(e.path());
    std::string first;
    std::getline(in, first);
    std::smatch m;
    ASSERT_TRUE(std::regex_match(first, m, expect_re)) << "corpus file lacks its expect comment";
    const std::size_t line = std::stoul(m[1]);
    try {
      load_printer_profile(e.path());
      ADD_FAILURE() << "loaded a malformed profile";
    } catch (const UserError& err) {
      const std::string msg = err.what();
      EXPECT_EQ(err.line(), line) << msg;
      EXPECT_NE(msg.find(e.path().string() + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
      EXPECT_NE(msg.find(std::string(m[2])), std::string::npos) << msg;
    }
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

// ---- Printer profile + material → slicer settings ----
#include "devices/profile/printer_slicer_settings.hpp"

TEST(PrinterSlicerSettings, EveryShippedMaterialGivesValidSettings) {
  const auto all = load_printer_profiles(src() / "firmware_profiles" / "printers");
  ASSERT_GE(all.size(), 3u);
  for (const PrinterProfile& p : all) {
    ASSERT_FALSE(p.materials.empty()) << p.id;
    for (const PrinterMaterial& m : p.materials) {
      const SlicerSettings s = slicer_settings(p, m);
      EXPECT_NO_THROW(validate(s)) << p.id << "/" << m.name;
      EXPECT_DOUBLE_EQ(s.bed_x_mm, p.bed.width_mm);
      EXPECT_DOUBLE_EQ(s.bed_y_mm, p.bed.depth_mm);
      EXPECT_DOUBLE_EQ(s.max_height_mm, p.bed.height_mm);
      EXPECT_DOUBLE_EQ(s.nozzle_diameter_mm, p.extruder.nozzle_mm);
      EXPECT_DOUBLE_EQ(s.layer_height_mm, m.layer_height_mm);
      EXPECT_DOUBLE_EQ(s.nozzle_temp_c, m.nozzle_c);
      EXPECT_DOUBLE_EQ(s.first_layer_bed_temp_c, m.first_layer_bed_c);
      EXPECT_EQ(s.start_gcode, p.start_gcode);
      EXPECT_LE(s.perimeter_speed_mm_s, p.max_feed_mm_s);
    }
  }
}

TEST(PrinterSlicerSettings, RelativeExtrusionFollowsTheStartGcode) {
  const auto dir = src() / "firmware_profiles" / "printers";
  PrinterProfile p = find_printer_profile(dir, "prusa-mk3s");
  p.start_gcode = "G90\nM83 ; relative E\nG28\n";
  EXPECT_TRUE(slicer_settings(p, p.materials.front()).relative_e);
  p.start_gcode = "G90\n; M83 only in a comment\nM82\n";
  EXPECT_FALSE(slicer_settings(p, p.materials.front()).relative_e);
}

TEST(PrinterSlicerSettings, UnknownMaterialListsTheKnownOnes) {
  const auto p = find_printer_profile(src() / "firmware_profiles" / "printers", "creality-ender3");
  try {
    printer_material(p, "unobtainium");
    FAIL() << "no error";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("pla"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unobtainium"), std::string::npos) << e.what();
  }
}
