// selfmotion switch NODE LAW / selfmotion request NODE VERB [ARGUMENT]: sends a NodeRequest to a
// running graph over DDS and waits for the node's reply.
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <utility>
#include <memory>
#include <random>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/messages.hpp"

namespace selfmotion::cli {

namespace {

constexpr const char* kSwitchUsage = R"(usage: selfmotion switch NODE LAW [--timeout S] [--domain N]

Asks the controller NODE of a running graph to switch to control law LAW (one of its laws:),
between two cycles and bumpless. Exits 0 when the node accepted, 1 when it refused or did not
answer within --timeout (default 5 s).
)";

constexpr const char* kRequestUsage = R"(usage: selfmotion request NODE VERB [ARGUMENT] [--timeout S] [--domain N]

Sends a request to NODE of a running graph (e.g. "hold", "resume" to a trajectory, "save" to a
map) and prints the reply.
)";

int send_request(const char* command, const std::string& node, const std::string& verb, const std::string& argument, double timeout,
                 std::uint32_t domain) {
  std::unique_ptr<dds::Participant> owned;
  try {
    owned = std::make_unique<dds::Participant>(domain, dds::loopback_config_xml());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "selfmotion %s: %s\n", command, e.what());
    return 1;
  }
  dds::Participant& participant = *owned;
  dds::Qos q;
  q.depth = 16;
  dds_qos_t* qos = dds::make_qos(q);
  dds::Entity writer(dds_create_writer(participant.get(), participant.topic("sm/_request", &selfmotion_msgs_NodeRequest_desc),
                                       qos, nullptr));
  dds::Entity reader(dds_create_reader(participant.get(), participant.topic("sm/_reply", &selfmotion_msgs_NodeReply_desc),
                                       qos, nullptr));
  dds_delete_qos(qos);

  msg::NodeRequest req{};
  req.id = std::random_device{}() | (static_cast<std::uint64_t>(std::random_device{}()) << 32);
  copy_bounded(req.node, node);
  copy_bounded(req.verb, verb);
  copy_bounded(req.argument, argument);

  // Discovery takes a moment: resend until the node answers or the time is up.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                                std::chrono::duration<double>(timeout));
  auto next_send = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline) {
    if (std::chrono::steady_clock::now() >= next_send) {
      dds_publication_matched_status_t matched;
      dds_get_publication_matched_status(writer.get(), &matched);
      if (matched.current_count > 0) dds_write(writer.get(), &req);
      next_send += std::chrono::milliseconds(250);
    }
    msg::NodeReply reply;
    void* ptr = &reply;
    dds_sample_info_t info;
    while (dds_take(reader.get(), &ptr, &info, 1, 1) > 0) {
      if (!info.valid_data || reply.id != req.id) continue;
      reply.message[sizeof(reply.message) - 1] = '\0';
      std::printf("%s: %s %s: %s\n", node.c_str(), verb.c_str(), argument.c_str(), reply.ok ? "ok" : reply.message);
      return reply.ok ? 0 : 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::fprintf(stderr, "selfmotion %s: no answer from node '%s' in domain %u within %.1f s\n", command, node.c_str(),
               domain, timeout);
  return 1;
}

int request_main(const char* name, int argc, char** argv, std::size_t min_args, const char* usage) {
  Args args(argc, argv, {"--timeout", "--domain"}, {});
  if (args.help()) return std::fputs(usage, stdout), 0;
  if (!args.error().empty()) return usage_error(name, args.error(), usage);
  const auto& pos = args.positional();
  if (pos.size() < min_args || pos.size() > 3) return usage_error(name, "wrong number of arguments", usage);
  if (std::string(name) == "switch" && pos.size() != 2) return usage_error(name, "expected NODE LAW", usage);
  double timeout = 5.0;
  std::uint32_t domain = 0;
  std::string error;
  std::optional<std::uint32_t> env;
  if (auto v = args.value("--timeout"); v && !parse_positive("--timeout", *v, timeout, error)) {
    return usage_error(name, error, usage);
  }
  if (auto v = args.value("--domain")) {
    if (!parse_domain("--domain", *v, domain, error)) return usage_error(name, error, usage);
  } else if (!env_domain(env, error)) {
    return usage_error(name, error, usage);
  } else if (env) {
    domain = *env;
  }
  // The message's fields are bounded: a longer name would be cut and reach another node.
  const std::pair<const char*, std::size_t> limits[] = {{"NODE", sizeof(msg::NodeRequest{}.node)},
                                                        {"VERB", sizeof(msg::NodeRequest{}.verb)},
                                                        {"ARGUMENT", sizeof(msg::NodeRequest{}.argument)}};
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const bool law = std::string(name) == "switch" && i == 1;
    const std::size_t field = law ? 2 : i;
    if (pos[i].size() >= limits[field].second) {
      return usage_error(name, std::string(law ? "LAW" : limits[field].first) + " '" + pos[i] + "' is too long (at most " +
                                   std::to_string(limits[field].second - 1) + " characters)", usage);
    }
  }
  if (std::string(name) == "switch") return send_request(name, pos[0], "switch", pos[1], timeout, domain);
  return send_request(name, pos[0], pos[1], pos.size() > 2 ? pos[2] : "", timeout, domain);
}

}  // namespace

int switch_command(int argc, char** argv) { return request_main("switch", argc, argv, 2, kSwitchUsage); }
int request_command(int argc, char** argv) { return request_main("request", argc, argv, 2, kRequestUsage); }

}  // namespace selfmotion::cli
