// Host network settings and security documents from the graph file, with the place of every
// value for the validator's messages; host_network() turns them into one process's Cyclone
// settings.
#include "graph_hosts.hpp"

#include <arpa/inet.h>

#include <filesystem>
#include <set>

namespace selfmotion {

namespace fs = std::filesystem;

namespace {

SourceLocation at(const YAML::Node& n, const std::string& file) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return {file, 1, 1};
  return {file, m.line + 1, m.column + 1};
}

// An IPv4 or IPv6 literal, optionally "address:port" for IPv4.
bool is_address(const std::string& text) {
  unsigned char buf[sizeof(in6_addr)];
  if (inet_pton(AF_INET, text.c_str(), buf) == 1 || inet_pton(AF_INET6, text.c_str(), buf) == 1) return true;
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || text.find(':') != colon) return false;
  const std::string port = text.substr(colon + 1);
  return !port.empty() && port.find_first_not_of("0123456789") == std::string::npos &&
         inet_pton(AF_INET, text.substr(0, colon).c_str(), buf) == 1;
}

bool read_string(const YAML::Node& n, const std::string& what, const std::string& file, Diagnostics& diag,
                 std::string& out) {
  if (!n.IsScalar() || n.Scalar().empty()) {
    diag.error(at(n, file), what + ": expected a non-empty string");
    return false;
  }
  out = n.Scalar();
  return true;
}

bool read_strings(const YAML::Node& n, const std::string& what, const std::string& file, Diagnostics& diag,
                  std::vector<std::string>& out, std::vector<SourceLocation>* where = nullptr) {
  out.clear();
  if (!n.IsSequence()) {
    diag.error(at(n, file), what + ": expected a list of strings, e.g. [a, b]");
    return false;
  }
  for (const auto& item : n) {
    std::string s;
    if (!read_string(item, what + " entry", file, diag, s)) return false;
    out.push_back(s);
    if (where) where->push_back(at(item, file));
  }
  return true;
}

void check_keys(const YAML::Node& map, const std::string& what, const std::string& file, Diagnostics& diag,
                const std::set<std::string>& allowed) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (allowed.count(it->first.Scalar())) continue;
    std::string known;
    for (const auto& k : allowed) known += (known.empty() ? "" : ", ") + k;
    diag.error(at(it->first, file), "unknown key '" + it->first.Scalar() + "' in " + what + " (expected one of: " + known + ")");
  }
}

}  // namespace

namespace detail {

dds::SecurityConfig parse_security(const YAML::Node& node, const std::string& what, const std::string& file,
                                   Diagnostics& diag) {
  dds::SecurityConfig s;
  if (!node.IsMap()) {
    diag.error(at(node, file), what + ": expected a mapping of certificate and document files");
    return s;
  }
  check_keys(node, what, file, diag,
             {"identity_ca", "certificate", "private_key", "permissions_ca", "governance", "permissions", "plugin_dir"});
  const fs::path dir = fs::path(file).parent_path();
  auto path = [&](const char* key, std::string& out) {
    const auto n = node[key];
    if (!n) return;
    std::string v;
    if (!read_string(n, what + " " + key, file, diag, v)) return;
    out = fs::path(v).is_absolute() ? v : (dir / v).lexically_normal().string();
  };
  path("identity_ca", s.identity_ca);
  path("certificate", s.identity_certificate);
  path("private_key", s.private_key);
  path("permissions_ca", s.permissions_ca);
  path("governance", s.governance);
  path("permissions", s.permissions);
  path("plugin_dir", s.plugin_dir);
  return s;
}

void parse_host_settings(HostSpec& host, const YAML::Node& settings, const std::string& file, Diagnostics& diag) {
  host.network = dds::NetworkConfig{};
  host.networked = host.peers_given = false;
  host.peer_where.clear();
  host.domain.reset();
  if (!settings.IsMap()) return;
  const std::string what = "host '" + host.name + "'";
  if (const auto n = settings["address"]) {
    std::string a;
    if (read_string(n, what + " address", file, diag, a)) {
      if (!is_address(a)) diag.error(at(n, file), what + " address: expected an IP address, got '" + a + "'");
      host.network.address = a;
      host.network.interface.clear();  // the address selects the interface
      host.networked = true;
    }
  }
  if (const auto n = settings["interface"]) {
    if (read_string(n, what + " interface", file, diag, host.network.interface)) host.networked = true;
  }
  if (const auto n = settings["peers"]) {
    if (read_strings(n, what + " peers", file, diag, host.network.peers, &host.peer_where)) {
      host.peers_given = host.networked = true;
    }
  }
  if (const auto n = settings["multicast"]) {
    try {
      host.network.multicast = n.as<bool>();
    } catch (const YAML::Exception&) {
      diag.error(at(n, file), what + " multicast: expected true or false");
    }
  }
  if (const auto n = settings["partitions"]) read_strings(n, what + " partitions", file, diag, host.network.partitions);
  auto integer = [&](const char* key, double lo, double hi, auto&& set) {
    const auto n = settings[key];
    if (!n) return;
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      v = lo - 1;
    }
    if (!n.IsScalar() || v < lo || v > hi || v != static_cast<int>(v)) {
      diag.error(at(n, file), what + " " + key + ": expected an integer in [" + std::to_string(static_cast<int>(lo)) +
                                  ", " + std::to_string(static_cast<int>(hi)) + "], got '" +
                                  (n.IsScalar() ? n.Scalar() : std::string("a collection")) + "'");
      return;
    }
    set(static_cast<int>(v));
  };
  integer("domain", 0, 230, [&](int v) { host.domain = v; });
  integer("max_participants", 1, 120, [&](int v) { host.network.max_participants = v; });
  integer("lease_ms", 50, 600000, [&](int v) { host.network.lease_s = v * 1e-3; });
  if (const auto n = settings["security"]) host.network.security = parse_security(n, what + " security", file, diag);
  // Without its own interface, a networked host leaves lo (loopback-only) for its address.
  if (host.networked && !settings["address"] && !settings["interface"]) host.network.interface.clear();
  if (host.networked && !host.peers_given) host.network.peers.clear();
}

void check_host_peers(const GraphSpec& graph, Diagnostics& diag) {
  for (const auto& h : graph.hosts) {
    for (std::size_t i = 0; i < h.network.peers.size(); ++i) {
      const std::string& p = h.network.peers[i];
      if (is_address(p)) continue;
      const HostSpec* other = graph.find_host(p);
      const SourceLocation where = i < h.peer_where.size() ? h.peer_where[i] : h.where;
      if (!other) {
        std::string names;
        for (const auto& o : graph.hosts) names += (names.empty() ? "" : ", ") + o.name;
        diag.error(where, "host '" + h.name + "' peers: expected an IP address or a host of the graph (" + names +
                              "), got '" + p + "'");
      } else if (other->network.address.empty()) {
        diag.error(where, "host '" + h.name + "' peers: host '" + p + "' has no address: to name it as a peer");
      }
    }
  }
}

}  // namespace detail

dds::NetworkConfig host_network(const GraphSpec& graph, const std::string& host) {
  const HostSpec* h = host.empty() ? nullptr : graph.find_host(host);
  dds::NetworkConfig net = h ? h->network : dds::NetworkConfig{};
  if (h && h->networked) {
    std::vector<std::string> peers;
    if (h->peers_given) {
      for (const auto& p : h->network.peers) {
        const HostSpec* other = graph.find_host(p);
        peers.push_back(other ? other->network.address : p);
      }
    } else {
      for (const auto& o : graph.hosts) {
        if (o.networked && !o.network.address.empty()) peers.push_back(o.network.address);
      }
    }
    net.peers = peers;
  }
  if (graph.security || net.security) {
    dds::SecurityConfig s = graph.security.value_or(dds::SecurityConfig{});
    if (net.security) {
      const dds::SecurityConfig& own = *net.security;
      for (auto [mine, base] : {std::pair{&own.identity_ca, &s.identity_ca},
                                {&own.identity_certificate, &s.identity_certificate},
                                {&own.private_key, &s.private_key},
                                {&own.permissions_ca, &s.permissions_ca},
                                {&own.governance, &s.governance},
                                {&own.permissions, &s.permissions},
                                {&own.plugin_dir, &s.plugin_dir}}) {
        if (!mine->empty()) *base = *mine;
      }
    }
    net.security = s;
  }
  return net;
}

}  // namespace selfmotion
