// selfmotion echo TOPIC: prints the samples of any topic as JSON lines. The topic's type comes
// from DDS discovery (the DCPSPublication built-in topic) unless --type names it.
#include <dds/dds.h>
#include <time.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "selfmotion/runtime/clock.hpp"
#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/runtime/messages.hpp"

namespace selfmotion::cli {

namespace {

constexpr const char* kEchoUsage = R"(usage: selfmotion echo TOPIC [--count N] [--timeout S] [--type TYPE] [--domain N]
                       [--graph GRAPH --host H]

Prints every sample published on TOPIC as one JSON object per line. Topics are named
sm/<node>/<output port>, e.g.  selfmotion echo sm/driver/joint_state --count 5
  --count N     stop after N samples
  --timeout S   give up after S seconds (default: run until Ctrl-C)
  --type TYPE   the IDL type (e.g. selfmotion::msgs::JointState), when no publisher is up yet
  --domain N    DDS domain id (default 0 or $SELFMOTION_DOMAIN)
  --graph GRAPH --host H
                listen with host H's network settings from GRAPH's hosts: section
                (default: the loopback-only configuration)
  --stamp       add "received_ns": CLOCK_MONOTONIC when the sample was taken
)";

std::atomic<bool> g_stop{false};
extern "C" void on_echo_signal(int) { g_stop = true; }

// Waits for a publication on `topic` and returns its type name ("" on timeout or signal).
std::string discover_type(dds_entity_t participant, const std::string& topic,
                          std::chrono::steady_clock::time_point deadline) {
  dds::Entity reader(dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr));
  while (!g_stop && std::chrono::steady_clock::now() < deadline) {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    const int n = dds_take(reader.get(), samples, infos, 16, 16);
    std::string found;
    for (int i = 0; i < n; ++i) {
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (infos[i].valid_data && ep->topic_name && topic == ep->topic_name) found = ep->type_name;
    }
    if (n > 0) dds_return_loan(reader.get(), samples, n);
    if (!found.empty()) return found;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return {};
}

}  // namespace

int echo_command(int argc, char** argv) {
  Args args(argc, argv, {"--count", "--timeout", "--type", "--domain", "--graph", "--host"}, {"--stamp"});
  if (args.help()) return std::fputs(kEchoUsage, stdout), 0;
  if (!args.error().empty()) return usage_error("echo", args.error(), kEchoUsage);
  if (args.positional().size() != 1) return usage_error("echo", "expected one TOPIC", kEchoUsage);
  const std::string topic = args.positional()[0];
  long count = -1;
  double timeout = 1e9;
  std::uint32_t domain = 0;
  std::string error;
  std::optional<std::uint32_t> env;
  if (auto v = args.value("--count"); v && !parse_count("--count", *v, count, error)) {
    return usage_error("echo", error, kEchoUsage);
  }
  if (auto v = args.value("--timeout"); v && !parse_positive("--timeout", *v, timeout, error)) {
    return usage_error("echo", error, kEchoUsage);
  }
  if (auto v = args.value("--domain")) {
    if (!parse_domain("--domain", *v, domain, error)) return usage_error("echo", error, kEchoUsage);
  } else if (!env_domain(env, error)) {
    return usage_error("echo", error, kEchoUsage);
  } else if (env) {
    domain = *env;
  }
  if (args.has("--host") && !args.has("--graph")) return usage_error("echo", "--host needs --graph", kEchoUsage);
  if (auto t = args.value("--type"); t && !find_message_type(*t)) {
    return usage_error("echo", "--type " + *t + ": not a message type this selfmotion knows", kEchoUsage);
  }
  std::signal(SIGINT, on_echo_signal);
  std::signal(SIGTERM, on_echo_signal);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                                std::chrono::duration<double>(timeout));
  dds::NetworkConfig net;
  if (auto g = args.value("--graph")) {
    Diagnostics diag;
    const GraphSpec spec = load_graph_file(*g, diag);
    const std::string host = args.value("--host").value_or("");
    if (!diag.empty() || !spec.find_host(host)) {
      std::fprintf(stderr, "selfmotion echo: --graph %s --host '%s': %s", g->c_str(), host.c_str(),
                   diag.empty() ? "no such host\n" : diag.str().c_str());
      return 2;
    }
    net = host_network(spec, host);
  }
  std::unique_ptr<dds::Participant> owned;
  try {
    owned = std::make_unique<dds::Participant>(domain, dds::config_xml(net), net.partitions);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "selfmotion echo: %s\n", e.what());
    return 1;
  }
  dds::Participant& participant = *owned;

  std::string type_name = args.value("--type").value_or("");
  if (type_name.empty()) type_name = discover_type(participant.get(), topic, deadline);
  if (type_name.empty()) {
    std::fprintf(stderr, "selfmotion echo: no publisher of '%s' found in domain %u\n", topic.c_str(), domain);
    return 1;
  }
  const MessageType* type = find_message_type(type_name);
  if (!type) {
    std::fprintf(stderr, "selfmotion echo: '%s' has type %s, which this selfmotion does not know\n", topic.c_str(),
                 type_name.c_str());
    return 1;
  }
  // Best effort matches every writer, reliable or not.
  dds::Qos echo_qos;
  echo_qos.reliability = dds::Reliability::kBestEffort;
  echo_qos.depth = 64;
  dds_qos_t* qos = dds::make_qos(echo_qos);
  dds::Entity reader(dds_create_reader(participant.subscriber(), participant.topic(topic, type->descriptor), qos, nullptr));
  dds_delete_qos(qos);
  dds::Entity waitset(dds_create_waitset(participant.get()));
  const dds_entity_t cond = dds_create_readcondition(reader.get(), DDS_ANY_STATE);
  dds_waitset_attach(waitset.get(), cond, 0);

  const bool stamp = args.has("--stamp");
  long printed = 0;
  while (!g_stop && (count < 0 || printed < count) && std::chrono::steady_clock::now() < deadline) {
    dds_waitset_wait(waitset.get(), nullptr, 0, DDS_MSECS(100));
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    const int n = dds_take(reader.get(), samples, infos, 16, 16);
    for (int i = 0; i < n && (count < 0 || printed < count); ++i) {
      if (!infos[i].valid_data) continue;
      if (stamp) {
        const long long ns = monotonic_ns();
        std::printf("{\"received_ns\": %lld, %s\n", ns, type->to_json(samples[i]).c_str() + 1);
      } else {
        std::printf("%s\n", type->to_json(samples[i]).c_str());
      }
      ++printed;
    }
    if (n > 0) dds_return_loan(reader.get(), samples, n);
    std::fflush(stdout);
  }
  return count < 0 || printed >= count ? 0 : 1;
}

}  // namespace selfmotion::cli
