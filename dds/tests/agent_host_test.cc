// The agent list of ftc-agents --agents: what it accepts, what it refuses (naming the item),
// and its text form, read back.
#include "ftc/dds/agent_host.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ftc::bus {
namespace {

std::string Refusal(const std::string& text, int n) {
  try {
    ParseAgentList(text, n);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(AgentList, ReadsIndicesRangesLeaderAndPlant) {
  EXPECT_EQ(ParseAgentList("3,4,7", 9), (std::vector<int>{3, 4, 7}));
  EXPECT_EQ(ParseAgentList("plant,2-4,leader", 5), (std::vector<int>{0, 2, 3, 4, 6}));  // sorted; plant = N + 1
  EXPECT_EQ(ParseAgentList("5", 5), (std::vector<int>{5}));
}

TEST(AgentList, RefusesWhatItCannotRunNamingTheItem) {
  EXPECT_NE(Refusal("3,9", 5).find("'9' is not a follower of N = 5"), std::string::npos);
  EXPECT_NE(Refusal("0", 5).find("'0' is not a follower"), std::string::npos);  // the leader is "leader"
  EXPECT_NE(Refusal("2-x", 5).find("'2-x' is not a follower"), std::string::npos);
  EXPECT_NE(Refusal("4-2", 5).find("'4-2': the range runs backwards"), std::string::npos);
  EXPECT_NE(Refusal("1-3,2", 5).find("names follower 2 twice"), std::string::npos);
  EXPECT_NE(Refusal("plant,plant", 5).find("names the plant twice"), std::string::npos);
  EXPECT_NE(Refusal("", 5).find("an empty item"), std::string::npos);
  EXPECT_NE(Refusal("1,", 5).find("an empty item"), std::string::npos);
  EXPECT_NE(Refusal("1.5", 5).find("'1.5' is not a follower"), std::string::npos);
}

TEST(AgentList, TextFormReadsBackAndNamesTheHost) {
  const std::vector<int> agents = {0, 1, 2, 3, 4, 7, 9, 10, 11};  // N = 10: 11 is the plant
  EXPECT_EQ(FormatAgentList(agents, 10), "leader,1-4,7,9-10,plant");
  EXPECT_EQ(ParseAgentList(FormatAgentList(agents, 10), 10), agents);
  EXPECT_EQ(HostName({26, 27, 28}, 50), "agents-26-28");
  EXPECT_EQ(HostName({0, 3, 7}, 9), "agents-leader+3+7");
}

}  // namespace
}  // namespace ftc::bus
