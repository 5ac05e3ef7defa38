#include "ftc/security.h"

#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "ftc/cli_enum.h"
#include "ftc/dds/bus.h"  // SecurityFiles, DdsTopicName
#include "ftc/inventory.h"
#include "ftc/process_group.h"
#include "ftc/run_output.h"
#include "ftc/scenario_yaml.h"

namespace ftc {

namespace fs = std::filesystem;

std::vector<std::string> SecurityIdentities(int n) {
  std::vector<std::string> ids = {"leader"};
  for (int i = 1; i <= n; ++i) ids.push_back("follower-" + std::to_string(i));
  ids.insert(ids.end(), {"plant", "orchestrator"});
  return ids;
}

int IdentityAgent(const std::string& identity, int n) {
  if (identity == "leader") return 0;
  if (identity == "plant") return n + 1;
  if (identity == "orchestrator") return -1;
  return std::stoi(identity.substr(std::strlen("follower-")));
}

std::string SubjectArg(const std::string& identity) {
  return "/O=ftc/CN=" + identity;
}

std::string SubjectRfc2253(const std::string& identity) {
  return "CN=" + identity + ",O=ftc";
}

namespace {

constexpr const char* kDomains = "<domains><id_range><min>0</min><max>232</max></id_range></domains>";
constexpr const char* kHeader =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" ";

std::string TopicList(const std::vector<std::string>& topics) {
  std::string out = "<topics>";
  for (const auto& t : topics) out += "<topic>" + t + "</topic>";
  // The run's partition is its id, chosen when it starts: any partition, same topics.
  return out + "</topics><partitions><partition>*</partition></partitions>";
}

std::string UtcTime(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  ::gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

void Openssl(const std::vector<std::string>& args, const std::string& step) {
  std::vector<std::string> argv = {"openssl"};
  argv.insert(argv.end(), args.begin(), args.end());
  const Finished r = RunToCompletion(argv);
  if (r.rc != 0)
    throw std::runtime_error("security init: " + step + ": openssl exited with " + std::to_string(r.rc) + ": " +
                             (r.output.empty() ? "no message" : r.output));
}

/// An EC P-256 key (ECDSA-SHA256 and ECDH, both of which PKI-DH supports), mode 600.
void NewKey(const std::string& path) {
  Openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", path}, "key " + path);
  if (::chmod(path.c_str(), 0600) != 0)
    throw std::runtime_error("security init: chmod " + path + ": " + std::strerror(errno));
}

/// S/MIME signature by the CA: the form in which Access-Permissions reads both documents.
void Sign(const std::string& dir, const std::string& xml, const std::string& p7s) {
  Openssl({"smime", "-sign", "-text", "-in", xml, "-out", p7s, "-signer", dir + "/ca.cert.pem", "-inkey",
           dir + "/ca.key.pem"},
          "signing " + xml);
}

void MakeIdentity(const std::string& dir, const std::string& id, int days) {
  const std::string base = dir + "/" + id;
  NewKey(base + ".key.pem");
  Openssl({"req", "-new", "-key", base + ".key.pem", "-subj", SubjectArg(id), "-out", base + ".csr"},
          "request of " + id);
  Openssl({"x509", "-req", "-in", base + ".csr", "-CA", dir + "/ca.cert.pem", "-CAkey", dir + "/ca.key.pem",
           "-CAcreateserial", "-days", std::to_string(days), "-sha256", "-out", base + ".cert.pem"},
          "certificate of " + id);
  fs::remove(base + ".csr");
}

void Write(const std::string& path, const std::string& text) {
  if (const std::string error = WriteTextFile(path, text); !error.empty())
    throw std::runtime_error("security init: " + error);
}

void CopyInto(const std::string& from, const std::string& to_dir) {
  const fs::path to = fs::path(to_dir) / fs::path(from).filename();
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  fs::permissions(to, fs::status(from).permissions());
}

/// DIR/hosts/HOST/: the CA certificate, the governance, and the identity files of the
/// agents the inventory places on HOST (never the CA key): what to copy to that machine.
void WriteHostBundles(const std::string& dir, const Inventory& inv, const std::vector<std::string>& ids) {
  for (const auto& h : inv.hosts) {
    const std::string hd = dir + "/hosts/" + h.name;
    fs::create_directories(hd);
    fs::permissions(hd, fs::perms::owner_all);
    CopyInto(dir + "/ca.cert.pem", hd);
    CopyInto(dir + "/governance.p7s", hd);
    for (const auto& id : ids) {
      if (id == "orchestrator" || inv.HostOf(id).name != h.name) continue;
      for (const char* ext : {".cert.pem", ".key.pem", ".permissions.p7s"}) CopyInto(dir + "/" + id + ext, hd);
    }
  }
}

}  // namespace

std::string GovernanceXml() {
  return std::string(kHeader) +
         "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_governance.xsd\">\n"
         "<domain_access_rules><domain_rule>" +
         kDomains +
         "<allow_unauthenticated_participants>false</allow_unauthenticated_participants>"
         "<enable_join_access_control>true</enable_join_access_control>"
         "<discovery_protection_kind>ENCRYPT</discovery_protection_kind>"
         "<liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>"
         "<rtps_protection_kind>ENCRYPT</rtps_protection_kind>"
         "<topic_access_rules><topic_rule>"
         "<topic_expression>*</topic_expression>"
         "<enable_discovery_protection>true</enable_discovery_protection>"
         "<enable_liveliness_protection>true</enable_liveliness_protection>"
         "<enable_read_access_control>true</enable_read_access_control>"
         "<enable_write_access_control>true</enable_write_access_control>"
         "<metadata_protection_kind>ENCRYPT</metadata_protection_kind>"
         "<data_protection_kind>ENCRYPT</data_protection_kind>"
         "</topic_rule></topic_access_rules>"
         "</domain_rule></domain_access_rules>\n</dds>\n";
}

std::string PermissionsXml(const std::string& identity, const bus::TopicGrant& grant, const std::string& not_before,
                           const std::string& not_after) {
  std::string x = std::string(kHeader) +
                  "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n<permissions><grant name=\"" +
                  identity + "\"><subject_name>" + SubjectRfc2253(identity) + "</subject_name><validity><not_before>" +
                  not_before + "</not_before><not_after>" + not_after + "</not_after></validity><allow_rule>" +
                  kDomains;
  if (!grant.publish.empty()) x += "<publish>" + TopicList(grant.publish) + "</publish>";
  if (!grant.subscribe.empty()) x += "<subscribe>" + TopicList(grant.subscribe) + "</subscribe>";
  return x + "</allow_rule><default>DENY</default></grant></permissions>\n</dds>\n";
}

namespace {
/// The text between <tag> and </tag> in `doc` (the first such section), or "".
std::string Section(const std::string& doc, const std::string& tag) {
  const std::size_t from = doc.find("<" + tag + ">");
  const std::size_t to = doc.find("</" + tag + ">", from);
  return from == std::string::npos || to == std::string::npos ? "" : doc.substr(from, to - from);
}
}  // namespace

bus::TopicGrant NamedGrant(const Graph& g, int agent, Naming naming) {
  bus::TopicGrant t = bus::GrantOf(g, agent);
  for (auto* list : {&t.publish, &t.subscribe}) {
    for (std::string& topic : *list) topic = bus::DdsTopicName(topic, naming);
  }
  return t;
}

std::vector<std::string> SecureDirProblems(const std::string& dir, const Scenario& s, Naming naming) {
  std::vector<std::string> gaps;
  const int n = s.n();
  const std::string remedy = "; make the permissions for this scenario: ftc security init --scenario SCENARIO" +
                             std::string(naming == Naming::kRos2 ? " --naming ros2" : "") + " DIR";
  std::vector<std::string> named;  // each file once (ca.cert.pem serves every identity)
  for (const std::string& id : SecurityIdentities(n)) {
    for (const std::string& file : bus::SecurityFiles(dir, id).All()) {
      if (std::find(named.begin(), named.end(), file) != named.end()) continue;
      named.push_back(file);
      if (std::ifstream(file).good()) continue;
      gaps.push_back("--secure " + dir + ": " + file + ": " + std::strerror(errno));
    }
  }
  if (!gaps.empty()) return gaps;  // the permissions are read once every file is there
  for (const std::string& id : SecurityIdentities(n)) {
    const std::string path = dir + "/" + id + ".permissions.p7s";
    std::ifstream in(path, std::ios::binary);
    const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bus::TopicGrant need = NamedGrant(s.graph, IdentityAgent(id, n), naming);
    for (const auto& [what, topics] : {std::pair{"publish", need.publish}, std::pair{"subscribe", need.subscribe}}) {
      const std::string granted = Section(doc, what);
      for (const std::string& t : topics) {
        if (granted.find("<topic>" + t + "</topic>") == std::string::npos)
          gaps.push_back("--secure " + dir + " with the scenario's graph: " + id + " may not " + what + " " + t +
                         remedy);
      }
    }
  }
  return gaps;
}

void AddSecurityOptions(CLI::App* app, SecurityInitOptions& o) {
  app->add_option("dir", o.dir, "directory to create (mode 700)")->required();
  app->add_option("--scenario", o.scenario,
                  "scenario whose graph the permissions follow (default: the paper's example)")
      ->check(CLI::ExistingFile);
  app->add_option("--inventory", o.inventory, "inventory: also write DIR/hosts/HOST/ with only that host's identities")
      ->check(CLI::ExistingFile);
  app->add_option("--days", o.days, "validity of certificates and permissions [days]")->check(CLI::Range(1, 36500));
  AddEnumOption(*app, "--naming", o.naming,
                "the topic names the permissions grant: ftc's, or ROS 2's for ftc run --naming ros2 (docs/ros2.md)");
}

int SecurityInit(const SecurityInitOptions& o) {
  const Scenario s = o.scenario.empty() ? DefaultScenario() : LoadScenarioFile(o.scenario);
  const int n = s.n();
  std::optional<Inventory> inv;
  if (!o.inventory.empty()) inv = LoadInventory(o.inventory, n);
  const std::string& dir = o.dir;
  if (fs::exists(dir + "/ca.key.pem"))
    throw std::runtime_error("security init: " + dir + " already holds a CA (ca.key.pem); choose a new directory");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("security init: cannot create " + dir + ": " + ec.message());
  fs::permissions(dir, fs::perms::owner_all, ec);
  if (ec) throw std::runtime_error("security init: cannot make " + dir + " private: " + ec.message());

  NewKey(dir + "/ca.key.pem");
  Openssl({"req", "-x509", "-new", "-key", dir + "/ca.key.pem", "-subj", "/O=ftc/CN=ftc CA", "-days",
           std::to_string(o.days), "-sha256", "-out", dir + "/ca.cert.pem"},
          "CA certificate");
  const auto now = std::chrono::system_clock::now();
  const std::string not_before = UtcTime(now - std::chrono::hours(24));  // clocks of other hosts may lag
  const std::string not_after = UtcTime(now + std::chrono::hours(24) * o.days);
  Write(dir + "/governance.xml", GovernanceXml());
  Sign(dir, dir + "/governance.xml", dir + "/governance.p7s");
  const auto ids = SecurityIdentities(n);
  for (const auto& id : ids) {
    MakeIdentity(dir, id, o.days);
    const std::string xml = dir + "/" + id + ".permissions.xml";
    Write(xml, PermissionsXml(id, NamedGrant(s.graph, IdentityAgent(id, n), o.naming), not_before, not_after));
    Sign(dir, xml, dir + "/" + id + ".permissions.p7s");
  }
  fs::remove(dir + "/ca.cert.srl");
  if (inv) WriteHostBundles(dir, *inv, ids);
  if (o.quiet) return 0;
  std::printf("%s: a CA, %zu identities (%s ... orchestrator), governance and permissions for N = %d; valid %d days\n",
              dir.c_str(), ids.size(), ids.front().c_str(), n, o.days);
  std::printf("run with: ftc run%s --secure %s\n", o.scenario.empty() ? "" : (" " + o.scenario).c_str(), dir.c_str());
  std::printf("keep %s/ca.key.pem offline: it signs new identities and permissions\n", dir.c_str());
  return 0;
}

}  // namespace ftc
