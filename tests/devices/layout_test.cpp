// Layout JSON as cut input: sheets of placed parts, each polygon one closed outline.
#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "devices/plan/layout_input.hpp"

using namespace coverit;
using namespace coverit::devices;

TEST(Layout, ReadsSheetsAndClosesPolygons) {
  const auto sheets = parse_layout(R"({"sheets":[{"width_mm":300,"length_mm":500,"parts":[
      {"id":"a","polygon":[[10,10],[40,10],[40,30]]},
      {"id":7,"polygon":[[50,50],[60,50],[60,60],[50,50]]}]},
    {"width_mm":300,"length_mm":500,"parts":[]}]})",
                                   "t.json");
  ASSERT_EQ(sheets.size(), 2u);
  ASSERT_EQ(sheets[0].outlines.size(), 2u);
  EXPECT_EQ(sheets[0].part_ids, (std::vector<std::string>{"a", "7"}));
  EXPECT_EQ(sheets[0].outlines[0].size(), 4u);  // closed
  EXPECT_EQ(sheets[0].outlines[0].back(), (PointMm{10, 10}));
  EXPECT_EQ(sheets[0].outlines[1].size(), 4u);  // already closed
  EXPECT_DOUBLE_EQ(sheets[0].width_mm, 300);
  EXPECT_TRUE(sheets[1].outlines.empty());
}

TEST(Layout, ErrorsNameTheFileSheetAndPart) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_layout(text, "bad.json");
    } catch (const UserError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{").find("bad.json"), std::string::npos);
  EXPECT_NE(message(R"({"sheet":[]})").find("\"sheets\""), std::string::npos);
  EXPECT_NE(message(R"({"sheets":[{"width_mm":0,"length_mm":5,"parts":[]}]})").find("width_mm"), std::string::npos);
  const std::string off = message(R"({"sheets":[{"width_mm":100,"length_mm":100,"parts":[{"id":"p9","polygon":[[1,1],[200,1],[1,5]]}]}]})");
  EXPECT_NE(off.find("sheet 0 part p9"), std::string::npos) << off;
  EXPECT_NE(off.find("outside the sheet"), std::string::npos) << off;
  EXPECT_NE(message(R"({"sheets":[{"width_mm":100,"length_mm":100,"parts":[{"id":"p","polygon":[[1,1],[2,2]]}]}]})").find("at least 3"),
            std::string::npos);
  EXPECT_NE(message(R"({"sheets":[{"width_mm":100,"length_mm":100,"parts":[{"id":"p","polygon":[[1,1],[2],[3,3]]}]}]})").find("[x, y]"),
            std::string::npos);
}
