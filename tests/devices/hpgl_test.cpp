#include <gtest/gtest.h>

#include "devices/protocol/hpgl.hpp"

using namespace coverit::devices;
using namespace coverit::devices::hpgl;

TEST(Hpgl, EncodesTheCutterSubset) {
  EXPECT_EQ(encode(Command{Op::IN, {}}), "IN;");
  EXPECT_EQ(encode(Command{Op::SP, {1}}), "SP1;");
  EXPECT_EQ(encode(Command{Op::VS, {30}}), "VS30;");
  EXPECT_EQ(encode(Command{Op::FS, {80}}), "FS80;");
  EXPECT_EQ(encode(pen_up({400, -40})), "PU400,-40;");
  EXPECT_EQ(encode(pen_down({{1, 2}, {3, 4}})), "PD1,2,3,4;");
  EXPECT_EQ(encode(Command{Op::PA, {}}), "PA;");
  EXPECT_EQ(encode(Command{Op::PR, {10, 0}}), "PR10,0;");
  EXPECT_EQ(encode(Command{Op::OA, {}}), "OA;");
  EXPECT_EQ(encode(Command{Op::OS, {}}), "OS;");
  EXPECT_EQ(encode(Command{Op::OE, {}}), "OE;");
  EXPECT_EQ(encode(Command{Op::OH, {}}), "OH;");
  EXPECT_EQ(encode(Command{Op::EscB, {}}), "\x1b.B");
  EXPECT_EQ(encode(Command{Op::EscO, {}}), "\x1b.O");
  EXPECT_EQ(encode(Command{Op::EscE, {}}), "\x1b.E");
  EXPECT_EQ(encode(std::vector<Command>{{Op::IN, {}}, {Op::SP, {1}}}), "IN;SP1;");
}

TEST(Hpgl, RoundTripsThroughTheDeviceParser) {
  const std::vector<Command> cs = {{Op::IN, {}}, {Op::SP, {2}}, pen_up({0, 0}), pen_down({{40, 40}, {80, -1200}}),
                                   {Op::OA, {}}, {Op::EscB, {}}};
  const std::string bytes = encode(cs);
  std::string_view rest = bytes;
  std::vector<Command> back;
  while (!rest.empty()) {
    const Parsed p = parse_command(rest);
    ASSERT_EQ(p.status, Parsed::Status::Ok) << rest;
    back.push_back(p.command);
    rest.remove_prefix(p.consumed);
  }
  EXPECT_EQ(back, cs);
}

TEST(Hpgl, DeviceParserRejectsMalformedInput) {
  EXPECT_EQ(parse_command("PD1,2").status, Parsed::Status::Incomplete);
  EXPECT_EQ(parse_command("").status, Parsed::Status::Incomplete);
  EXPECT_EQ(parse_command("\x1b.").status, Parsed::Status::Incomplete);
  auto unknown = parse_command("ZZ1;PU;");
  EXPECT_EQ(unknown.status, Parsed::Status::Error);
  EXPECT_EQ(unknown.error, 1);
  EXPECT_EQ(unknown.consumed, 4u);
  EXPECT_EQ(parse_command("PD1,2,3;").error, 2);
  EXPECT_EQ(parse_command("PD1,x;").error, 3);
  EXPECT_EQ(parse_command("PD1,;").error, 2);
  EXPECT_EQ(parse_command("IN5;").error, 2);
  EXPECT_EQ(parse_command("\x1b.Z").error, 12);
  EXPECT_EQ(parse_command("\x1bxB").error, 11);
  EXPECT_EQ(parse_command(" ;\nPU 1 2;").command, (Command{Op::PU, {1, 2}}));
}

TEST(Hpgl, DecodesRepliesAndFlowControl) {
  ReplyDecoder d;
  auto ev = d.feed("\x13" "10");
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, Event::Kind::Xoff);
  ev = d.feed("24\r\x11" "1,2,1\r\n");
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(ev[0], (Event{Event::Kind::Reply, "1024"}));
  EXPECT_EQ(ev[1].kind, Event::Kind::Xon);
  EXPECT_EQ(ev[2].text, "1,2,1");
  EXPECT_EQ(parse_number("1024"), 1024);
  EXPECT_FALSE(parse_number("10x"));
  EXPECT_FALSE(parse_number(""));
  auto pos = parse_position("400,-80,1");
  ASSERT_TRUE(pos);
  EXPECT_EQ(pos->x, 400);
  EXPECT_EQ(pos->y, -80);
  EXPECT_EQ(pos->pen, 1);
  EXPECT_FALSE(parse_position("400,80"));
  EXPECT_FALSE(parse_position("400,80,7"));
  EXPECT_FALSE(parse_position("a,b,c"));
  EXPECT_FALSE(parse_position(""));
  // A runaway reply is cut, not grown forever.
  ReplyDecoder d2;
  auto long_ev = d2.feed(std::string(300, '9'));
  ASSERT_EQ(long_ev.size(), 1u);
  EXPECT_FALSE(parse_number(long_ev[0].text));
  EXPECT_EQ(error_text(16), "input buffer overflowed");
}
