// Writes valid frames of each type into the fuzzer's seed corpus folder (created if missing),
// so the fuzz run starts from frames the current codec writes.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "sample_frames.hpp"
#include "selfmotion/ppseco/codec.hpp"

namespace {

using namespace selfmotion::ppseco;

template <typename Frame>
bool write_seed(const std::string& path, const Frame& frame) {
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  const std::size_t size = encode(frame, buffer);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(buffer.data()), static_cast<std::streamsize>(size));
  return size > 0 && out.good();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  selfmotion::ppseco::test::FrameSampler sampler(31);
  EnumerationResponse all_joints;
  all_joints.joint_count = kJointCount;
  for (std::uint8_t i = 0; i < kJointCount; ++i)
    all_joints.joints[i] = {static_cast<std::uint8_t>(i + 1), 1};
  EnumerationResponse three = all_joints;
  three.joint_count = 3;
  const bool ok = write_seed(dir + "/command", sampler.command()) &&
                  write_seed(dir + "/status", sampler.status()) &&
                  write_seed(dir + "/enumeration_request", EnumerationRequest{1, 2}) &&
                  write_seed(dir + "/enumeration_response", all_joints) &&
                  write_seed(dir + "/enumeration_response_3", three);
  if (!ok) {
    std::fprintf(stderr, "fuzz_seeds: cannot write the corpus into %s\n", dir.c_str());
    return 1;
  }
  return 0;
}
