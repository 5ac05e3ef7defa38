#include "ftc/dds/translate.h"

#include <gtest/gtest.h>

#include <limits>

namespace ftc::bus {
namespace {

TEST(Translate, RoundTripsCoreTypesExactly) {
  const LeaderEstimate e{0.1 + 0.2, -1.0 / 3.0};
  const auto m = ToMsg(3, 42, e, 7);
  EXPECT_EQ(m.agent(), 3u);
  EXPECT_EQ(m.step(), 42);
  EXPECT_EQ(FromMsg(m).xhat, e.xhat);
  EXPECT_EQ(FromMsg(m).vhat, e.vhat);
  const PlantState p{2.5, -0.25};
  EXPECT_EQ(FromMsg(ToMsg(0, 1, p, 0)).x, 2.5);
  EXPECT_EQ(FromMsg(ToLeaderMsg(1, p, 0)).v, -0.25);
  EXPECT_EQ(ToControlMsg(2, 5, 1.5, 0).u(), 1.5);
}

TEST(Translate, HostileSamplesAreNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto bad = Check(ToMsg(3, 10, LeaderEstimate{nan, 0.0}, 0), 3);
  ASSERT_TRUE(bad);
  EXPECT_NE(bad->find("ftc/est/3: follower 3 sent non-finite xhat = nan for period 10"), std::string::npos) << *bad;
  bad = Check(ToMsg(4, 10, LeaderEstimate{1.0, 0.0}, 0), 3);
  ASSERT_TRUE(bad);
  EXPECT_NE(bad->find("claims to come from agent 4"), std::string::npos) << *bad;
  bad = Check(ToMsg(3, -1, LeaderEstimate{1.0, 0.0}, 0), 3);
  ASSERT_TRUE(bad);
  EXPECT_NE(bad->find("negative period"), std::string::npos);
  EXPECT_TRUE(Check(ToLeaderMsg(0, PlantState{std::numeric_limits<double>::infinity(), 0.0}, 0)).has_value());
  EXPECT_TRUE(Check(ToMsg(2, 0, PlantState{0.0, nan}, 0), 2).has_value());
  EXPECT_TRUE(Check(ToMsg(2, 0, PlantState{0.0, 0.0}, 0), 1).has_value());
  EXPECT_TRUE(Check(ToControlMsg(1, 0, nan, 0), 1).has_value());
  EXPECT_FALSE(Check(ToControlMsg(1, 0, 2.0, 0), 1).has_value());
  EXPECT_FALSE(Check(ToMsg(3, 0, LeaderEstimate{1.0, 2.0}, 0), 3).has_value());
}

TEST(Translate, OneTopicPerPublishingAgent) {
  EXPECT_EQ(EstimateTopic(3), "ftc/est/3");
  EXPECT_EQ(PlantTopic(0), "ftc/plant/0");
  EXPECT_EQ(ControlTopic(5), "ftc/control/5");
  EXPECT_NE(EstimateTopic(1), EstimateTopic(2));
}

}  // namespace
}  // namespace ftc::bus
