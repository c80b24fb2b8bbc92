#include <gtest/gtest.h>

#include "devices/protocol/gpgl.hpp"

using namespace coverit::devices;
using namespace coverit::devices::gpgl;

TEST(Gpgl, EncodesCommandsWithEtx) {
  EXPECT_EQ(encode(Command{Op::Init, {}}), std::string("\x1b\x04"));
  EXPECT_EQ(encode(Command{Op::Status, {}}), std::string("\x1b\x05"));
  EXPECT_EQ(encode(Command{Op::Move, {100, 200}}), std::string("M100,200\x03"));
  EXPECT_EQ(encode(Command{Op::Draw, {1, 2, 3, 4}}), std::string("D1,2,3,4\x03"));
  EXPECT_EQ(encode(Command{Op::Speed, {5}}), std::string("!5\x03"));
  EXPECT_EQ(encode(Command{Op::Force, {10}}), std::string("FX10\x03"));
  EXPECT_EQ(encode(Command{Op::BladeOffset, {18}}), std::string("FC18\x03"));
  EXPECT_EQ(encode(Command{Op::Tool, {1}}), std::string("J1\x03"));
  EXPECT_EQ(encode(Command{Op::Orientation, {1}}), std::string("FN1\x03"));
  EXPECT_EQ(encode(Command{Op::TB, {71}}), std::string("TB71\x03"));
  EXPECT_EQ(encode(Command{Op::Home, {}}), std::string("H\x03"));
  EXPECT_EQ(encode(Command{Op::Firmware, {}}), std::string("FG\x03"));
}

TEST(Gpgl, RoundTrip) {
  const std::vector<Command> cs = {{Op::Init, {}}, {Op::Speed, {3}}, {Op::Force, {12}}, {Op::Move, {0, -5}},
                                   {Op::Draw, {10, 10, 20, 0}}, {Op::Status, {}}, {Op::Home, {}}};
  const std::string b = encode(cs);
  std::string_view rest = b;
  std::vector<Command> back;
  while (true) {
    const Parsed p = parse_command(rest);
    if (p.status == Parsed::Status::Incomplete) break;
    ASSERT_EQ(p.status, Parsed::Status::Ok) << p.error;
    back.push_back(p.command);
    rest.remove_prefix(p.consumed);
  }
  EXPECT_EQ(back, cs);
}

TEST(Gpgl, DeviceParserRejectsMalformed) {
  EXPECT_EQ(parse_command("M1,2").status, Parsed::Status::Incomplete);
  EXPECT_EQ(parse_command("\x1b").status, Parsed::Status::Incomplete);
  EXPECT_EQ(parse_command("M1\x03").status, Parsed::Status::Error);
  EXPECT_EQ(parse_command("D1,2,3\x03").status, Parsed::Status::Error);
  EXPECT_EQ(parse_command("Q1\x03").status, Parsed::Status::Error);
  EXPECT_EQ(parse_command("M1,z\x03").status, Parsed::Status::Error);
  EXPECT_EQ(parse_command("\x1bQ").status, Parsed::Status::Error);
  const Parsed fx = parse_command("FX10\x03");
  EXPECT_EQ(fx.command.op, Op::Force);  // not "F" + "X10"
}

TEST(Gpgl, DecodesStatusAndText) {
  ReplyDecoder d;
  auto ev = d.feed("0\x03" "1");
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, Event::Kind::Status);
  EXPECT_EQ(ev[0].status, Status::Ready);
  ev = d.feed("\x03" "2\x03" "3\x03" "CAMEO V1.10    \x03" "9\x03");
  ASSERT_EQ(ev.size(), 5u);
  EXPECT_EQ(ev[0].status, Status::Moving);
  EXPECT_EQ(ev[1].status, Status::NoMedia);
  EXPECT_EQ(ev[2].status, Status::Paused);
  EXPECT_EQ(ev[3].kind, Event::Kind::Text);
  EXPECT_EQ(ev[3].text, "CAMEO V1.10");
  EXPECT_EQ(ev[4].kind, Event::Kind::Text);  // "9" is no status
  ReplyDecoder d2;
  EXPECT_EQ(d2.feed(std::string(600, 'x')).size(), 2u);  // runaway reply cut at 256
}
