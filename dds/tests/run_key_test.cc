#include "ftc/dds/run_key.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "ftc_msgs.h"

namespace ftc::bus {
namespace {

RunKey Filled(unsigned char byte) {
  RunKey k{};
  k.fill(byte);
  return k;
}

// RFC 4868, section 2.7.2.1 (HMAC-SHA-256 with 32-byte keys): an independent reference.
TEST(RunKey, MacIsHmacSha256AsRfc4868Gives) {
  EXPECT_EQ(Mac(Filled(0x0b), "Hi There"), "198a607eb44bfbc69903a0f1cf2bbdc5ba0aa3f3d9ae3c1c7a3b1696a0b68cf7");
  RunKey jefe{};
  for (std::size_t i = 0; i < jefe.size(); ++i) jefe[i] = static_cast<unsigned char>("Jefe"[i % 4]);
  EXPECT_EQ(Mac(jefe, "what do ya want for nothing?"),
            "167f928588c5cc2eef8e3093caa0e87c9ff566a14794aa61648d81621a2a40c6");
}

TEST(RunKey, HexRoundTripsAndBadTextIsNamed) {
  const RunKey k = NewRunKey();
  std::string why;
  const auto back = ParseRunKey(" " + RunKeyHex(k) + "\n", &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(*back, k);
  EXPECT_FALSE(ParseRunKey("abc", &why));
  EXPECT_NE(why.find("64 hex digits"), std::string::npos) << why;
  EXPECT_FALSE(ParseRunKey(std::string(63, '0') + "g", &why));
  EXPECT_NE(why.find("character 64"), std::string::npos) << why;
  EXPECT_NE(NewRunKey(), k);  // drawn afresh: two runs never share a key
}

TEST(RunKey, ReadFromAFileOrNamesTheSource) {
  const auto path = std::filesystem::temp_directory_path() / ("ftc-run-key-" + std::to_string(::getpid()));
  const RunKey k = Filled(7);
  std::ofstream(path) << RunKeyHex(k) << "\n";
  std::string why;
  const auto got = ReadRunKey(path.string(), &why);
  ASSERT_TRUE(got) << why;
  EXPECT_EQ(*got, k);
  std::filesystem::remove(path);
  EXPECT_FALSE(ReadRunKey(path.string(), &why));
  EXPECT_NE(why.find(path.string()), std::string::npos) << why;
}

TEST(RunKey, CanonicalTextIsTheFieldsInIdlOrder) {
  ftc_msgs::AgentStatus m;
  m.agent(2);
  m.state(1);
  m.step(-1);
  m.pid(4242);
  m.stamp_ns(17);
  m.clock_offset_s(1.0);  // IEEE-754 bits 0x3ff0000000000000
  m.message("ok");
  m.writers("est/2=01.02");
  m.foreign(0);
  m.foreign_from("");
  m.version("v");
  m.seq(3);
  EXPECT_EQ(CanonicalText(m), "AgentStatus\n2\n1\n-1\n4242\n17\n3ff0000000000000\nok\nest/2=01.02\n0\n\nv\n3\n");
  ftc_msgs::RunControl c;
  c.command(1);
  c.t0_ns(5);
  c.seq(9);
  c.writers("w");
  EXPECT_EQ(CanonicalText(c), "RunControl\n1\n5\n9\nw\n");
}

TEST(RunKey, EveryFieldIsCoveredAndOnlyTheKeyVerifies) {
  const RunKey k = Filled(1);
  ftc_msgs::AgentStatus m;
  m.agent(2);
  m.pid(10);
  m.writers("est/2=aa.bb");
  m.seq(1);
  Sign(k, m);
  EXPECT_TRUE(Authentic(k, m));
  EXPECT_FALSE(Authentic(Filled(2), m));  // another run's key
  ftc_msgs::AgentStatus changed = m;
  changed.writers("est/2=cc.dd");  // an intruder's writer table under the genuine mac
  EXPECT_FALSE(Authentic(k, changed));
  changed = m;
  changed.clock_offset_s(1e-300);
  EXPECT_FALSE(Authentic(k, changed));
  changed = m;
  changed.mac("");
  EXPECT_FALSE(Authentic(k, changed));
  ftc_msgs::RunControl c;
  c.command(2);
  c.seq(4);
  Sign(k, c);
  EXPECT_TRUE(Authentic(k, c));
  c.seq(5);  // a replayed STOP relabelled
  EXPECT_FALSE(Authentic(k, c));
}

}  // namespace
}  // namespace ftc::bus
