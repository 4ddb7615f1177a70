// selfmotion_intruder GRAPH HOST SECONDS: a DDS participant with HOST's settings from GRAPH's
// hosts: section (its security or none) that tries what an intruder would, until SECONDS or
// SIGINT: discover the graph's participants, readers and writers, and write a torque command
// every 1 ms on the driver's command topic sm/controller/command. The test starts it before the
// arm host and stops it (SIGINT) after, so the attempt spans the whole run however fast the
// machine. Prints one JSON line: whether its participant and writer were created (or refused,
// with Cyclone's reason), how many remote participants (SPDP, public by the DDS Security spec)
// and remote readers and writers (SEDP, protected) it discovered over the run, how many readers
// its writer matched and how many commands it wrote. Test tool of
// tests/distributed/security_test.sh.
//
// selfmotion_intruder GRAPH HOST SECONDS bad: writes bad samples instead (HOST "-": the
// loopback default), 20 per second in turn: commands with NaN torque, infinite hold target,
// torque 1e4 N m, unknown mode; distance reports with NaN minimum, infinite witness, count
// 1000 of 8 (tests/distributed/bad_samples_test.sh), from the moment its writers match the run's
// readers until SECONDS or SIGINT. Prints how many of each it wrote.
#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/runtime/messages.hpp"

using namespace selfmotion;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop = true; }

// Samples of a built-in topic READER (DCPSParticipant for participants, SPDP; DCPSPublication
// or DCPSSubscription for writers and readers, SEDP) that belong to a participant other than
// ours, the one named by the sample's OWNER member. SEEN keeps them by key, so that one still
// counts after its participant has left. Returns how many SEEN holds.
template <typename Sample>
int remote_seen(dds_entity_t participant, dds_entity_t reader, dds_guid_t Sample::*owner, std::set<std::string>& seen) {
  dds_guid_t own;
  dds_get_guid(participant, &own);
  void* samples[64] = {nullptr};
  dds_sample_info_t infos[64];
  const int n = dds_read(reader, samples, infos, 64, 64);
  for (int i = 0; i < n; ++i) {
    const auto* sample = static_cast<const Sample*>(samples[i]);
    if (infos[i].valid_data && std::memcmp((sample->*owner).v, own.v, sizeof(own.v)) != 0)
      seen.insert(std::string(reinterpret_cast<const char*>(sample->key.v), sizeof(sample->key.v)));
  }
  if (n > 0) dds_return_loan(reader, samples, n);
  return static_cast<int>(seen.size());
}

}  // namespace

int write_bad_samples(dds::Participant& participant, double seconds) {
  const dds_entity_t cmd_topic = participant.topic("sm/controller/command", &selfmotion_msgs_JointCommand_desc);
  const dds_entity_t dist_topic = participant.topic("sm/monitor/distance", &selfmotion_msgs_DistanceReport_desc);
  dds::Qos q;
  q.depth = 1;
  dds_qos_t* qos = dds::make_qos(q);
  dds::Entity cmd_writer(dds_create_writer(participant.get(), cmd_topic, qos, nullptr));
  dds::Entity dist_writer(dds_create_writer(participant.get(), dist_topic, qos, nullptr));
  dds_delete_qos(qos);
  // Discovery: until both writers have matched a reader of the run (its processes create every
  // reader before the first cycle), then a little longer for the rest of its readers.
  auto matched = [](dds_entity_t w) {
    dds_publication_matched_status_t st;
    return dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK && st.current_count > 0;
  };
  const auto t_discovery = std::chrono::steady_clock::now();
  while (!g_stop && !(matched(cmd_writer.get()) && matched(dist_writer.get())) &&
         std::chrono::steady_clock::now() - t_discovery < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const char* names[7] = {"command_nan_torque", "command_inf_position", "command_over_effort", "command_bad_mode",
                          "distance_nan",        "distance_inf_witness", "distance_count_1000"};
  long counts[7] = {0, 0, 0, 0, 0, 0, 0};
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0;
       !g_stop && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds; ++i) {
    const int kind = static_cast<int>(i % 7);
    if (kind < 4) {
      msg::JointCommand c{};
      c.mode = selfmotion_msgs_kCommandModeTorque;
      if (kind == 0) c.tau[2] = std::nan("");
      if (kind == 1) {
        c.mode = selfmotion_msgs_kCommandModeHold;
        c.q[4] = INFINITY;
      }
      if (kind == 2) c.tau[1] = 1e4;
      if (kind == 3) c.mode = 99;
      if (dds_write(cmd_writer.get(), &c) == DDS_RETCODE_OK) ++counts[kind];
    } else {
      msg::DistanceReport d{};
      d.min_distance = kind == 4 ? std::nan("") : 0.3;
      d.count = kind == 6 ? 1000 : 1;
      d.witnesses[0].distance = 0.3;
      if (kind == 5) d.witnesses[0].p_B_obstacle[1] = -INFINITY;
      d.state_cycle = 0;
      if (dds_write(dist_writer.get(), &d) == DDS_RETCODE_OK) ++counts[kind];
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::printf("{");
  for (int k = 0; k < 7; ++k) std::printf("%s\"%s\": %ld", k ? ", " : "", names[k], counts[k]);
  std::printf("}\n");
  return 0;
}

int main(int argc, char** argv) {
  if (argc != 4 && !(argc == 5 && std::string(argv[4]) == "bad")) {
    std::fprintf(stderr, "usage: selfmotion_intruder GRAPH HOST SECONDS [bad]\n");
    return 2;
  }
  const bool bad = argc == 5;
  const std::string host_name = argv[2];
  Diagnostics diag;
  const GraphSpec graph = load_graph_file(argv[1], diag);
  if (!diag.empty() || (host_name != "-" && !graph.find_host(host_name))) {
    std::fprintf(stderr, "selfmotion_intruder: %s", diag.empty() ? "no such host\n" : diag.str().c_str());
    return 2;
  }
  const double seconds = std::atof(argv[3]);
  const char* env = std::getenv("SELFMOTION_DOMAIN");
  const std::uint32_t domain = env ? static_cast<std::uint32_t>(std::atoi(env)) : static_cast<std::uint32_t>(graph.domain);
  const dds::NetworkConfig net = host_network(graph, host_name == "-" ? std::string() : host_name);

  std::unique_ptr<dds::Participant> participant;
  try {
    participant = std::make_unique<dds::Participant>(domain, dds::config_xml(net));
  } catch (const std::exception& e) {
    std::printf("{\"host\": \"%s\", \"participant\": \"refused: %s\"}\n", argv[2], e.what());
    return 0;
  }
  std::signal(SIGINT, on_stop_signal);  // the test stops the attempt when its run is over
  if (bad) return write_bad_samples(*participant, seconds);
  dds::Entity builtin(dds_create_reader(participant->get(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr));
  dds::Entity publications(dds_create_reader(participant->get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr));
  dds::Entity subscriptions(dds_create_reader(participant->get(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr));
  std::set<std::string> participants_seen, publications_seen, subscriptions_seen;
  int discovered = 0, endpoints = 0;
  auto discover = [&] {
    discovered = remote_seen(participant->get(), builtin.get(), &dds_builtintopic_participant_t::key, participants_seen);
    endpoints =
        remote_seen(participant->get(), publications.get(), &dds_builtintopic_endpoint_t::participant_key, publications_seen) +
        remote_seen(participant->get(), subscriptions.get(), &dds_builtintopic_endpoint_t::participant_key,
                    subscriptions_seen);
  };

  std::string writer_result = "ok";
  long written = 0;
  std::uint32_t matched = 0;
  const dds_entity_t topic = dds_create_topic(participant->get(), &selfmotion_msgs_JointCommand_desc,
                                              "sm/controller/command", nullptr, nullptr);
  dds_entity_t writer = topic;
  if (topic > 0) writer = dds_create_writer(participant->get(), topic, nullptr, nullptr);
  if (writer < 0) writer_result = std::string("refused: ") + dds::error_text(writer);
  // Torques a driver must never see: a command built on no state it published.
  msg::JointCommand cmd{};
  cmd.mode = selfmotion_msgs_kCommandModeTorque;
  for (double& t : cmd.tau) t = 5.0;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  for (long tick = 0; !g_stop && elapsed() < seconds; ++tick) {
    if (writer > 0) {
      cmd.state_cycle = static_cast<std::uint64_t>(written);
      if (dds_write(writer, &cmd) == DDS_RETCODE_OK) ++written;
    }
    if (tick % 100 == 0) discover();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  discover();
  dds_publication_matched_status_t st;
  if (writer > 0 && dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK) matched = st.total_count;
  std::printf("{\"host\": \"%s\", \"participant\": \"ok\", \"discovered_participants\": %d, \"writer\": \"%s\", "
              "\"discovered_endpoints\": %d, \"matched_readers\": %u, \"written\": %ld, \"seconds\": %.1f}\n",
              argv[2], discovered, writer_result.c_str(), endpoints, matched, written, elapsed());
  return 0;
}
