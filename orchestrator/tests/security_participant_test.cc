// A secure participant made from `ftc security init`'s files: its GUID prefix is the identity
// prefix ftc computes (IdentityGuidPrefix), Fast DDS being the independent judge. Labelled
// "dds" with the other tests that create participants: Fast DDS 2.9's own writer teardown
// trips ASan's new-delete-type-mismatch check (StatisticsWriterImpl deleted as RTPSWriter
// listener), so it stays out of the ASan unit pass.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "ftc/dds/bus.h"
#include "ftc/security.h"

namespace ftc {
namespace {

// Fast DDS derives a secure participant's GUID prefix from its certificate (PKI-DH): a
// participant made from `ftc security init`'s files must carry IdentityGuidPrefix's bytes.
TEST(IdentityPrefix, IsTheOneFastDdsGivesTheSecureParticipant) {
  const std::string dir = std::filesystem::temp_directory_path() / ("ftc-sec-test-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  SecurityInitOptions o;
  o.dir = dir;
  ASSERT_EQ(SecurityInit(o), 0);
  bus::BusOptions bo;
  bo.domain = bus::FreeDomain(180, 4);
  bo.name = "follower-2";
  bo.security_dir = dir;
  {
    bus::Bus b(bo);
    auto w = b.MakeWriter<ftc_msgs::Estimate>(bus::EstimateTopic(2), bus::Qos::kLockstep);
    const bus::IdentityPrefix expected = bus::IdentityGuidPrefix(dir + "/follower-2.cert.pem");
    const bus::IdentityPrefix other = bus::IdentityGuidPrefix(dir + "/follower-3.cert.pem");
    const bus::WriterId id = w->Id();
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), id.begin())) << bus::ToHex(id);
    EXPECT_FALSE(std::equal(other.begin(), other.end(), id.begin()));
    b.Shutdown();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ftc
