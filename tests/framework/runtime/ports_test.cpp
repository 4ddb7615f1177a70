// InputPort's takes on real Cyclone readers: a KEEP_LAST 1 reader (the default connection) gives
// the newest sample and then nothing, with one take; a deeper one gives every waiting sample in
// order; each reports its depth. Domain 207, loopback only; the writes are synchronous to the in-process readers.
#include <gtest/gtest.h>

#include <vector>

#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/messages.hpp"
#include "selfmotion/runtime/ports.hpp"

namespace {

using namespace selfmotion;

dds::Participant& participant() {
  static dds::Participant p(207, dds::loopback_config_xml());
  return p;
}

struct Pair {
  dds_entity_t writer = 0, reader = 0;
};

Pair make_pair(const std::string& topic_name, int depth) {
  const dds_entity_t topic = participant().topic(topic_name, &selfmotion_msgs_JointState_desc);
  dds::Qos q;
  q.depth = depth;
  dds_qos_t* qos = dds::make_qos(q);
  Pair p{dds_create_writer(participant().publisher(), topic, qos, nullptr),
         dds_create_reader(participant().subscriber(), topic, qos, nullptr)};
  dds_delete_qos(qos);
  return p;
}

void write_cycle(dds_entity_t writer, std::uint64_t cycle) {
  msg::JointState s{};
  s.stamp.cycle = cycle;
  ASSERT_EQ(dds_write(writer, &s), DDS_RETCODE_OK);
}

const PortSpec kSpec{"joint_state", nullptr, "test", false};

TEST(InputPort, AKeepLastOneReaderGivesTheNewestThenNothing) {
  const Pair p = make_pair("ports_test_one", 1);
  ASSERT_GT(p.reader, 0);
  InputPort<msg::JointState> in(kSpec, p.reader);
  EXPECT_EQ(in.history_depth(), 1);
  msg::JointState s{};
  EXPECT_FALSE(in.take(s));
  for (std::uint64_t c = 1; c <= 3; ++c) write_cycle(p.writer, c);
  ASSERT_TRUE(in.take(s));
  EXPECT_EQ(s.stamp.cycle, 3u);
  EXPECT_FALSE(in.take(s));
  write_cycle(p.writer, 4);
  std::vector<std::uint64_t> seen;
  EXPECT_EQ(in.take_each(s, [&](const msg::JointState& m) { seen.push_back(m.stamp.cycle); }), 1);
  EXPECT_EQ(seen, std::vector<std::uint64_t>{4});
  EXPECT_EQ(in.take_each(s, [&](const msg::JointState&) { ADD_FAILURE() << "nothing waits"; }), 0);
  EXPECT_EQ(in.received(), 2u);
}

TEST(InputPort, ADeeperReaderGivesEveryWaitingSampleInOrder) {
  const Pair p = make_pair("ports_test_deep", 8);
  ASSERT_GT(p.reader, 0);
  InputPort<msg::JointState> in(kSpec, p.reader);
  EXPECT_EQ(in.history_depth(), 8);
  msg::JointState s{};
  for (std::uint64_t c = 1; c <= 5; ++c) write_cycle(p.writer, c);
  std::vector<std::uint64_t> seen;
  EXPECT_EQ(in.take_each(s, [&](const msg::JointState& m) { seen.push_back(m.stamp.cycle); }), 5);
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  for (std::uint64_t c = 6; c <= 8; ++c) write_cycle(p.writer, c);
  ASSERT_TRUE(in.take(s));
  EXPECT_EQ(s.stamp.cycle, 8u);  // the newest of three, the older two taken with it
  EXPECT_FALSE(in.take(s));
  EXPECT_EQ(in.received(), 8u);
}

TEST(InputPort, AKeepAllReaderAndAnUnconnectedPortHaveNoDepth) {
  const dds_entity_t topic = participant().topic("ports_test_all", &selfmotion_msgs_JointState_desc);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t reader = dds_create_reader(participant().subscriber(), topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(reader, 0);
  EXPECT_EQ(InputPort<msg::JointState>(kSpec, reader).history_depth(), std::nullopt);
  EXPECT_EQ(InputPort<msg::JointState>(kSpec, 0).history_depth(), std::nullopt);
}

}  // namespace
