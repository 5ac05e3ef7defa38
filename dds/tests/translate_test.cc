#include "ftc/dds/translate.h"

#include "ftc/dds/bus.h"   // DdsTopicName, DdsTypeName
#include "ftc/dds/node.h"  // ParseMute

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
  EXPECT_EQ(ToControlMsg(2, 5, 1.5, 0).u()[0], 1.5);
}

TEST(Translate, HostileSamplesAreNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // A run on a line names the value alone; without a dimension (kAnyFinite) with its entry.
  auto bad = Check(ToMsg(3, 10, LeaderEstimate{nan, 0.0}, 0), 3, PlausibleMagnitudes(PaperExample()));
  ASSERT_TRUE(bad);
  EXPECT_NE(bad->find("ftc/est/3: follower 3 sent non-finite xhat = nan for period 10"), std::string::npos) << *bad;
  bad = Check(ToMsg(3, 10, LeaderEstimate{nan, 0.0}, 0), 3);
  ASSERT_TRUE(bad);
  EXPECT_NE(bad->find("non-finite xhat_1 = nan"), std::string::npos) << *bad;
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

// A finite but absurd value is refused with the scenario's limits. The paper's example has
// scale 1 + max(|x_i(0)| = 10, leader reach 1 + 4 * 3^2 / 2 = 19) = 20 (T = 3 s, u0max = 4):
// states up to 2e7, controls up to 2e10.
TEST(Translate, ValuesBeyondTheScenariosLimitsAreRefused) {
  const PlausibleLimits l = PlausibleMagnitudes(PaperExample());
  EXPECT_DOUBLE_EQ(l.state, 2e7);
  EXPECT_DOUBLE_EQ(l.control, 2e10);
  const auto forged = ToMsg(3, 7, LeaderEstimate{1e300, 0.0}, 0);
  EXPECT_TRUE(Plausible(forged, 3));  // finite: only the limits catch it
  EXPECT_FALSE(Plausible(forged, 3, l));
  const auto why = Check(forged, 3, l);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("xhat = 1e+300 for period 7, beyond the scenario's plausible 2e+07"), std::string::npos) << *why;
  EXPECT_FALSE(Plausible(ToControlMsg(1, 0, 3e10, 0), 1, l));
  EXPECT_TRUE(Plausible(ToControlMsg(1, 0, 1e10, 0), 1, l));
  EXPECT_FALSE(Plausible(ToMsg(2, 0, PlantState{0.0, -3e7}, 0), 2, l));
  EXPECT_TRUE(Plausible(ToLeaderMsg(0, PlantState{-1e7, 0.0}, 0), 0, l));
}

// A run in R^d sends d-vectors: axis a in entry a, every entry from d on exactly 0.
TEST(Translate, VectorsCarryEachAxisAndZeroBeyond) {
  const LeaderEstimate e[2] = {{1.5, -2.0}, {0.25, 3.0}};
  const auto m = ToMsg(2, 9, e, 2, 0);
  EXPECT_EQ(FromMsg(m, 0).xhat, 1.5);
  EXPECT_EQ(FromMsg(m, 1).vhat, 3.0);
  EXPECT_EQ(m.xhat()[2], 0.0);
  EXPECT_EQ(m.vhat()[2], 0.0);
  const double u[3] = {1.0, -1.0, 0.5};
  const auto c = ToControlMsg(1, 0, u, 3, 0);
  EXPECT_EQ(FromMsg(c, 2), 0.5);
  const PlantState p[3] = {{1, 2}, {3, 4}, {5, 6}};
  EXPECT_EQ(FromMsg(ToMsg(0, 0, p, 3, 0), 2).v, 6.0);
  EXPECT_EQ(FromMsg(ToLeaderMsg(0, p, 2, 0), 1).x, 3.0);
  EXPECT_EQ(ToLeaderMsg(0, p, 2, 0).x()[2], 0.0);  // d = 2: the third entry is not sent
}

// An entry beyond the run's dimension is refused (a sample of another run, or a forged one):
// a plane run (d = 2) accepts (x, y, 0) only, and names the entry.
TEST(Translate, EntriesBeyondTheDimensionAreRefused) {
  PlausibleLimits plane = PlausibleMagnitudes(PaperExample());
  plane.axes = 2;
  const LeaderEstimate e[3] = {{1.0, 0.0}, {2.0, 0.0}, {0.5, 0.0}};
  EXPECT_TRUE(Plausible(ToMsg(3, 1, e, 2, 0), 3, plane));
  const auto forged = ToMsg(3, 1, e, 3, 0);
  EXPECT_FALSE(Plausible(forged, 3, plane));
  const auto why = Check(forged, 3, plane);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("follower 3 sent xhat_3 = 0.5 for period 1, but the run has dimension 2"), std::string::npos)
      << *why;
  // On a line (the paper's setting) a second entry is refused just the same.
  const PlausibleLimits line = PlausibleMagnitudes(PaperExample());
  EXPECT_EQ(line.axes, 1);
  EXPECT_FALSE(Plausible(ToMsg(3, 1, e, 2, 0), 3, line));
  EXPECT_TRUE(Plausible(ToMsg(3, 1, e, 1, 0), 3, line));
  // A used entry beyond the limits is named with its axis.
  const LeaderEstimate far[2] = {{1.0, 0.0}, {0.0, 1e300}};
  const auto bad = Check(ToMsg(3, 4, far, 2, 0), 3, plane);
  ASSERT_TRUE(bad.has_value());
  EXPECT_NE(bad->find("vhat_2 = 1e+300 for period 4, beyond"), std::string::npos) << *bad;
  const double u[2] = {0.0, std::numeric_limits<double>::quiet_NaN()};
  const auto nan_u = Check(ToControlMsg(1, 0, u, 2, 0), 1, plane);
  ASSERT_TRUE(nan_u.has_value());
  EXPECT_NE(nan_u->find("non-finite u_2 = nan"), std::string::npos) << *nan_u;
}

// Rejection (what lock-step periods call) refuses exactly what Check explains: Plausible and
// Check agree on every hostile case above, and a good sample costs no words.
TEST(Translate, RejectionAgreesWithCheck) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PlausibleLimits plane = PlausibleMagnitudes(PaperExample());
  plane.axes = 2;
  const LeaderEstimate three[3] = {{1.0, 0.0}, {2.0, 0.0}, {0.5, 0.0}};
  const std::vector<ftc_msgs::Estimate> estimates = {ToMsg(3, 10, LeaderEstimate{nan, 0.0}, 0),
                                                     ToMsg(4, 10, LeaderEstimate{1.0, 0.0}, 0),
                                                     ToMsg(3, -1, LeaderEstimate{1.0, 0.0}, 0),
                                                     ToMsg(3, 7, LeaderEstimate{1e300, 0.0}, 0),
                                                     ToMsg(3, 1, three, 3, 0),
                                                     ToMsg(3, 1, three, 2, 0),
                                                     ToMsg(3, 0, LeaderEstimate{1.0, 2.0}, 0)};
  for (const auto& m : estimates) {
    EXPECT_EQ(Rejection(m, 3, plane).has_value(), Check(m, 3, plane).has_value()) << m.step();
    EXPECT_EQ(Rejection(m, 3, plane).has_value(), !Plausible(m, 3, plane)) << m.step();
  }
  EXPECT_FALSE(Rejection(ToMsg(3, 1, three, 2, 0), 3, plane).has_value());
  EXPECT_EQ(Rejection(ToControlMsg(1, 0, nan, 0), 1, plane), Check(ToControlMsg(1, 0, nan, 0), 1, plane));
  EXPECT_EQ(Rejection(ToMsg(2, 0, PlantState{0.0, 0.0}, 0), 1, plane),
            Check(ToMsg(2, 0, PlantState{0.0, 0.0}, 0), 1, plane));
  EXPECT_EQ(Rejection(ToLeaderMsg(-1, PlantState{0.0, 0.0}, 0), 0, plane),
            Check(ToLeaderMsg(-1, PlantState{0.0, 0.0}, 0), 0, plane));
}

TEST(Translate, OneTopicPerPublishingAgent) {
  EXPECT_EQ(EstimateTopic(3), "ftc/est/3");
  EXPECT_EQ(PlantTopic(0), "ftc/plant/0");
  EXPECT_EQ(ControlTopic(5), "ftc/control/5");
  EXPECT_NE(EstimateTopic(1), EstimateTopic(2));
}

}  // namespace

// ROS 2's conventions (design article "Topic and Service name mapping to DDS"; rosidl's
// dds_ type names), written out by hand: rt/ before a topic, pkg::msg::dds_::Name_ for a type.
TEST(MuteWindow, ParsesAndNamesWhatIsWrong) {
  const auto w = ParseMute("2:1.0:1.5", true);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->agent, 2);
  EXPECT_EQ(w->from_s, 1.0);
  EXPECT_EQ(w->to_s, 1.5);
  EXPECT_EQ(ParseMute("0.5:2", false)->to_s, 2.0);
  EXPECT_FALSE(ParseMute("", true));
  auto error = [](const std::string& text, bool with_agent) {
    try {
      ParseMute(text, with_agent);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("2:1.0", true), "'2:1.0' is not I:FROM:TO");
  EXPECT_EQ(error("x:1:2", true), "I 'x' in 'x:1:2' is not a number (I:FROM:TO)");
  EXPECT_EQ(error("0:1:2", true), "I '0' in '0:1:2' is not a follower index");
  EXPECT_EQ(error("1.5:1", false), "'1.5:1': FROM must be >= 0 and below TO (FROM:TO, seconds)");
  EXPECT_EQ(error("1:nan", false), "TO 'nan' in '1:nan' is not a number (FROM:TO)");
}

TEST(Naming, Ros2TopicAndTypeNames) {
  EXPECT_EQ(DdsTopicName("ftc/leader", Naming::kRos2), "rt/ftc/leader");
  EXPECT_EQ(DdsTopicName("ftc/est/3", Naming::kRos2), "rt/ftc/est/3");
  EXPECT_EQ(DdsTopicName("ftc/leader", Naming::kFtc), "ftc/leader");
  EXPECT_EQ(DdsTypeName("ftc_msgs::LeaderState", Naming::kRos2), "ftc_msgs::msg::dds_::LeaderState_");
  EXPECT_EQ(DdsTypeName("ftc_msgs::AgentStatus", Naming::kRos2), "ftc_msgs::msg::dds_::AgentStatus_");
  EXPECT_EQ(DdsTypeName("ftc_msgs::Estimate", Naming::kFtc), "ftc_msgs::Estimate");
}

}  // namespace ftc::bus
