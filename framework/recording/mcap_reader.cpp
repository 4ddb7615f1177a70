#include "selfmotion/recording/mcap_reader.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <vector>

namespace selfmotion::recording {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::uint8_t kOpFooter = 0x02, kOpChannel = 0x04, kOpMessage = 0x05, kOpChunk = 0x06, kOpDataEnd = 0x0F;

template <class T>
T le(const std::uint8_t* p) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(p[i]) << (8 * i));
  return v;
}

}  // namespace

void read_mcap_messages(const std::string& path,
                        const std::function<void(const std::string&, std::uint64_t, std::span<const std::uint8_t>)>& on_message) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const std::vector<std::uint8_t> f((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (f.size() < sizeof(kMagic) || std::memcmp(f.data(), kMagic, sizeof(kMagic)) != 0) {
    throw std::runtime_error(path + ": not an MCAP file (no magic)");
  }
  std::map<std::uint16_t, std::string> topics;
  std::size_t at = sizeof(kMagic);
  while (at + 9 <= f.size()) {
    const std::uint8_t op = f[at];
    const std::uint64_t len = le<std::uint64_t>(&f[at + 1]);
    const std::size_t body = at + 9;
    if (len > f.size() - body) throw std::runtime_error(path + ": record at byte " + std::to_string(at) + " is truncated");
    const std::uint8_t* b = &f[body];
    if (op == kOpChunk) throw std::runtime_error(path + ": chunked MCAP files are not supported (the recorder writes none)");
    if (op == kOpChannel && len >= 8) {
      const std::uint32_t n = le<std::uint32_t>(b + 4);
      if (8 + std::uint64_t{n} <= len) topics[le<std::uint16_t>(b)] = std::string(reinterpret_cast<const char*>(b + 8), n);
    } else if (op == kOpMessage && len >= 22) {
      const auto t = topics.find(le<std::uint16_t>(b));
      if (t != topics.end()) on_message(t->second, le<std::uint64_t>(b + 6), std::span<const std::uint8_t>(b + 22, len - 22));
    } else if (op == kOpDataEnd || op == kOpFooter) {
      return;
    }
    at = body + len;
  }
  // A file without DataEnd: a recording cut short (the run was killed); its messages are kept.
}

}  // namespace selfmotion::recording
