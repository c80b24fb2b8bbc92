#include <gtest/gtest.h>

#include <clocale>

#include "devices/protocol/grbl.hpp"

using namespace coverit::devices;
using namespace coverit::devices::grbl;

TEST(Grbl, EncodesLinesLocaleIndependently) {
  EXPECT_EQ(encode(Line{"G21", {}, {}, {}, {}, {}, {}}), "G21\n");
  EXPECT_EQ(encode(Line{"G1", 1.5, -2.0, {}, 600.0, {}, {}}), "G1 X1.5 Y-2 F600\n");
  EXPECT_EQ(encode(Line{"G0", 0.0004, 10.12345, {}, {}, {}, {}}), "G0 X0 Y10.123\n");
  EXPECT_EQ(encode(Line{"M3", {}, {}, {}, {}, 500.0, {}}), "M3 S500\n");
  EXPECT_EQ(encode(Line{"G0", {}, {}, 2.0, {}, {}, {}}), "G0 Z2\n");
  if (std::setlocale(LC_NUMERIC, "de_DE.UTF-8")) {
    EXPECT_EQ(encode(Line{"G1", 1.5, {}, {}, {}, {}, {}}), "G1 X1.5\n");
    std::setlocale(LC_NUMERIC, "C");
  }
}

TEST(Grbl, DecodesReplies) {
  ReplyDecoder d;
  auto ev = d.feed("ok\r\nerror:20\r\nALARM:1\r\n<Idle|MPos:1.000,2.500,0.000|Bf:15,128|FS:0,0>\r\nGrbl 1.1h ['$' for help]\r\n[MSG:Caution]\r\n");
  ASSERT_EQ(ev.size(), 6u);
  EXPECT_EQ(ev[0].kind, Event::Kind::Ok);
  EXPECT_EQ(ev[1].kind, Event::Kind::Error);
  EXPECT_EQ(ev[1].code, 20);
  EXPECT_EQ(ev[2].kind, Event::Kind::Alarm);
  EXPECT_EQ(ev[2].code, 1);
  EXPECT_EQ(ev[3].kind, Event::Kind::Status);
  EXPECT_EQ(ev[3].status.state, "Idle");
  EXPECT_DOUBLE_EQ(ev[3].status.y, 2.5);
  EXPECT_EQ(ev[3].status.planner_free, 15);
  EXPECT_EQ(ev[3].status.rx_free, 128);
  EXPECT_EQ(ev[4].kind, Event::Kind::Welcome);
  EXPECT_EQ(ev[5].kind, Event::Kind::Message);
}

TEST(Grbl, RejectsMalformedReplies) {
  for (const char* bad : {"okay", "error:", "error:x", "ALARM:-1", "<Idle|MPos:1,2,3|Bf:15>", "<Idle|MPos:a,b,c>", "<|MPos:1,2,3>",
                          "<Run>", "garbage", "<Idle|MPos:1,2,3"}) {
    EXPECT_EQ(parse_reply(bad).kind, Event::Kind::Malformed) << bad;
  }
  EXPECT_EQ(parse_reply("<Hold:0|MPos:0,0,0>").status.state, "Hold");
}

TEST(Grbl, DeviceParser) {
  auto p = parse_line("G1 X1.5 Y-2 F600");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.line.code, "G1");
  EXPECT_DOUBLE_EQ(*p.line.x, 1.5);
  EXPECT_DOUBLE_EQ(*p.line.f, 600);
  EXPECT_TRUE(parse_line("  ; comment").empty);
  EXPECT_TRUE(parse_line("(just a note)").empty);
  EXPECT_EQ(parse_line("G1 X1 X2").error, 25);
  EXPECT_EQ(parse_line("G1 X").error, 2);
  EXPECT_EQ(parse_line("G1 #5").error, 1);
  EXPECT_EQ(parse_line("G1 Q5").error, 20);
  EXPECT_EQ(parse_line("g0x1y2").line.code, "G0");
}
