// The graph's hosts: section to Cyclone settings: parsing with places, peers by host name, the
// security merge, the generated XML (loopback default unchanged), and Cyclone accepting it.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <fstream>

#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/graph.hpp"

namespace {

using namespace selfmotion;

GraphSpec load_text(const std::string& name, const std::string& text, Diagnostics& diag) {
  const std::string file = "/tmp/selfmotion_host_config_" + name + ".yaml";
  std::ofstream(file) << text;
  return load_graph_file(file, diag);
}

TEST(HostConfig, LoopbackDefaultIsUnchanged) {
  // The configuration every test and single-host run has used since the start, verbatim.
  EXPECT_EQ(dds::loopback_config_xml(),
            "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
            "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
            "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
            "</Discovery></Domain></CycloneDDS>");
  GraphSpec g;
  EXPECT_EQ(dds::config_xml(host_network(g, "")), dds::loopback_config_xml());
  Diagnostics diag;
  const GraphSpec plain = load_text("plain", "hosts: {a: {}, b: {}}\n", diag);
  ASSERT_TRUE(diag.empty()) << diag.str();
  EXPECT_EQ(dds::config_xml(host_network(plain, "a")), dds::loopback_config_xml());
}

TEST(HostConfig, DistributedGraphGivesUnicastPeersWithoutMulticast) {
  Diagnostics diag;
  const GraphSpec g = load_graph_file(std::string(SELFMOTION_SOURCE_DIR) + "/configs/solar_panel_distributed.yaml", diag);
  ASSERT_TRUE(diag.empty()) << diag.str();
  const dds::NetworkConfig arm = host_network(g, "arm");
  EXPECT_EQ(arm.address, "198.51.100.1");
  EXPECT_TRUE(arm.interface.empty());
  EXPECT_FALSE(arm.multicast);
  EXPECT_EQ(arm.peers, (std::vector<std::string>{"198.51.100.1", "198.51.100.2", "198.51.100.3"}));
  const std::string xml = dds::config_xml(arm);
  EXPECT_NE(xml.find("<NetworkInterface address=\"198.51.100.1\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer address=\"198.51.100.3\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<LeaseDuration>1000ms</LeaseDuration><SPDPInterval>250ms</SPDPInterval>"), std::string::npos);
  EXPECT_EQ(xml.find("Security"), std::string::npos);
  for (const auto& n : g.nodes) {
    const std::string& h = g.host_of(n);
    EXPECT_TRUE(h == "arm" || h == "perception" || h == "planner") << n.name << " on " << h;
  }
  EXPECT_EQ(g.host_of(*g.find_node("controller")), "arm");
  EXPECT_EQ(g.host_of(*g.find_node("monitor")), "perception");
}

TEST(HostConfig, PeersByHostNamePartitionsDomainAndErrorsWithPlaces) {
  Diagnostics diag;
  const GraphSpec g = load_text("peers",
                                "hosts:\n"
                                "  a: {address: 198.51.100.7, peers: [b, 198.51.100.9], partitions: [cell1], domain: 7}\n"
                                "  b: {address: 198.51.100.8, multicast: true}\n",
                                diag);
  ASSERT_TRUE(diag.empty()) << diag.str();
  const dds::NetworkConfig a = host_network(g, "a");
  EXPECT_EQ(a.peers, (std::vector<std::string>{"198.51.100.8", "198.51.100.9"}));
  EXPECT_EQ(a.partitions, std::vector<std::string>{"cell1"});
  EXPECT_EQ(g.find_host("a")->domain, 7);
  EXPECT_TRUE(host_network(g, "b").multicast);

  Diagnostics bad;
  load_text("bad",
            "hosts:\n"
            "  a: {address: 198.51.100.300, peers: [nowhere], lease_ms: 5, colour: red}\n"
            "  b: {}\n",
            bad);
  const std::string text = bad.str();
  EXPECT_NE(text.find("selfmotion_host_config_bad.yaml:2:16: error: host 'a' address: expected an IP address, got "
                      "'198.51.100.300'"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("host 'a' peers: expected an IP address or a host of the graph (a, b), got 'nowhere'"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("host 'a' lease_ms: expected an integer in [50, 600000]"), std::string::npos) << text;
  EXPECT_NE(text.find("unknown key 'colour' in host 'a'"), std::string::npos) << text;
}

TEST(HostConfig, SecurityMergesGraphDocumentsWithHostCertificates) {
  Diagnostics diag;
  const GraphSpec g = load_graph_file(
      std::string(SELFMOTION_SOURCE_DIR) + "/configs/solar_panel_distributed_secure.yaml", diag);
  ASSERT_TRUE(diag.empty()) << diag.str();
  const dds::NetworkConfig arm = host_network(g, "arm");
  ASSERT_TRUE(arm.security);
  const std::string dir = std::string(SELFMOTION_SOURCE_DIR) + "/configs/security/pki/";
  EXPECT_EQ(arm.security->identity_ca, dir + "identity_ca.pem");
  EXPECT_EQ(arm.security->identity_certificate, dir + "arm.pem");
  EXPECT_EQ(arm.security->private_key, dir + "arm_key.pem");
  EXPECT_EQ(arm.security->permissions, dir + "permissions.p7s");
  EXPECT_EQ(host_network(g, "perception").security->identity_certificate, dir + "perception.pem");
  const std::string xml = dds::config_xml(arm);
  EXPECT_NE(xml.find("<IdentityCertificate>file:" + dir + "arm.pem</IdentityCertificate>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("libdds_security_auth.so"), std::string::npos);
  dds::SecurityConfig missing;
  dds::NetworkConfig net;
  net.security = missing;
  EXPECT_THROW(dds::config_xml(net), std::invalid_argument);
}

TEST(HostConfig, CycloneAcceptsTheGeneratedConfiguration) {
  // A loopback host with a lease and a partition: Cyclone parses it and the participant joins.
  dds::NetworkConfig net;
  net.lease_s = 0.5;
  net.max_participants = 4;
  dds::Participant p(119, dds::config_xml(net), {"cell1"});
  EXPECT_GT(p.get(), 0);
  EXPECT_NE(p.subscriber(), p.get());
}

}  // namespace
