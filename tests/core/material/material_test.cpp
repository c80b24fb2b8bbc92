// The fields flattening, nesting and printing read from a material preset.
#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "core/material/material.hpp"

using namespace coverit;

namespace {
std::string preset(const std::string& linf, const std::string& rotations, const std::string& allowance = "3") {
  return "<material name=\"x\">\n<developability_tolerance>0.01</developability_tolerance>\n"
         "<stretch_limit>1.02</stretch_limit>\n<max_linf_stretch>" + linf + "</max_linf_stretch>\n"
         "<thickness_mm>1</thickness_mm>\n<grain>lengthwise</grain>\n<one_sided>true</one_sided>\n"
         "<seam_allowance_mm>" + allowance + "</seam_allowance_mm>\n<grain_rotations_deg>" + rotations +
         "</grain_rotations_deg>\n</material>\n";
}
}  // namespace

TEST(MaterialFields, ParsesFlatteningAndNestingFields) {
  const Material m = parse_material_xml(preset("1.2", "0, 180"), "x.xml");
  EXPECT_DOUBLE_EQ(m.stretch_limit, 1.02);
  EXPECT_DOUBLE_EQ(m.max_l2_stretch(), 1.02);
  EXPECT_DOUBLE_EQ(m.max_linf_stretch, 1.2);
  EXPECT_DOUBLE_EQ(m.seam_allowance_mm, 3);
  EXPECT_EQ(m.grain_rotations_deg, (std::vector<double>{0, 180}));
  EXPECT_FALSE(m.any_rotation());
  EXPECT_FALSE(m.mirror_allowed());
  EXPECT_TRUE(parse_material_xml(preset("1.2", "any"), "x.xml").any_rotation());
}

TEST(MaterialFields, BadValuesAreErrorsWithTheLine) {
  for (const char* rot : {"", "0,,180", "0,0", "360", "-90", "ninety"}) {
    try {
      parse_material_xml(preset("1.2", rot), "x.xml");
      ADD_FAILURE() << "no error for '" << rot << "'";
    } catch (const UserError& e) {
      EXPECT_EQ(e.line(), 9u) << rot;
      EXPECT_NE(std::string(e.what()).find("grain_rotations_deg"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(parse_material_xml(preset("1.01", "any"), "x.xml"), UserError);  // L∞ below L2
  EXPECT_THROW(parse_material_xml(preset("1.2", "any", "-1"), "x.xml"), UserError);
  const std::string no_linf = "<material name=\"x\"><developability_tolerance>0.01</developability_tolerance>"
                              "<stretch_limit>1.02</stretch_limit><thickness_mm>1</thickness_mm><grain>none</grain>"
                              "<one_sided>false</one_sided><seam_allowance_mm>0</seam_allowance_mm>"
                              "<grain_rotations_deg>any</grain_rotations_deg></material>";
  try {
    parse_material_xml(no_linf, "x.xml");
    ADD_FAILURE() << "no error";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("max_linf_stretch"), std::string::npos) << e.what();
  }
}

TEST(MaterialFields, ShippedPresetsCarryConsistentLimits) {
  for (const std::string& n : material_names()) {
    const Material m = find_material(n);
    EXPECT_GE(m.max_linf_stretch, m.stretch_limit) << n;
    EXPECT_GE(m.seam_allowance_mm, 0) << n;
    if (m.grain == Grain::None) EXPECT_TRUE(m.any_rotation()) << n;
    else EXPECT_FALSE(m.any_rotation()) << n;
  }
  EXPECT_DOUBLE_EQ(find_material("felt").max_l2_stretch(), 1.02);
  EXPECT_DOUBLE_EQ(find_material("paper").max_linf_stretch, 1.01);
}

TEST(MaterialFields, RotationsRoundTrip) {
  EXPECT_EQ(rotations_to_string({}), "any");
  EXPECT_EQ(rotations_to_string({0, 180}), "0,180");
  EXPECT_EQ(*parse_rotations(rotations_to_string({0, 90.5})), (std::vector<double>{0, 90.5}));
}

TEST(MaterialCut, PerFamilySettingsAreReadStrictly) {
  const std::string head = R"(<material name="t"><developability_tolerance>0.03</developability_tolerance><stretch_limit>1.02</stretch_limit>
<max_linf_stretch>1.25</max_linf_stretch><thickness_mm>1</thickness_mm><grain>none</grain><one_sided>false</one_sided>
<seam_allowance_mm>0</seam_allowance_mm><grain_rotations_deg>any</grain_rotations_deg>)";
  const Material m = parse_material_xml(head + R"(<cut family="any" passes="2" overcut-mm="1.5"/><cut family="gpgl" speed="3" force="30" from-back="true"/></material>)", "t.xml");
  ASSERT_EQ(m.cut.size(), 2u);
  EXPECT_EQ(m.cut_settings("grbl").passes, 2);   // falls back to "any"
  EXPECT_DOUBLE_EQ(*m.cut_settings("gpgl").force, 30);
  EXPECT_TRUE(m.cut_settings("gpgl").from_back);
  EXPECT_EQ(m.cut_settings("gpgl").passes, 1);
  auto message = [&](const std::string& cut) {
    try {
      (void)parse_material_xml(head + cut + "</material>", "t.xml");
    } catch (const UserError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"(<cut family="any" depth="2"/>)").find("unknown attribute 'depth'"), std::string::npos);
  EXPECT_NE(message(R"(<cut family="any" passes="30"/>)").find("out of range"), std::string::npos);
  EXPECT_NE(message(R"(<cut passes="2"/>)").find("'family' is missing"), std::string::npos);
  EXPECT_NE(message(R"(<cut family="any"/><cut family="any"/>)").find("given twice"), std::string::npos);
  EXPECT_NE(message(R"(<cut family="laser"/>)").find("not any, hpgl"), std::string::npos);
  EXPECT_NE(message(R"(<cut family="any">x</cut>)").find("attributes only"), std::string::npos);
  // fur is cut from the back on every family
  EXPECT_TRUE(find_material("fur").cut_settings("gpgl").from_back);
  EXPECT_TRUE(find_material("fur").cut_settings("grbl").from_back);
}
