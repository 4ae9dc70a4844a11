// Vehicle namespaces (lib/dds/include/flight/dds/topics.hpp): with FLIGHT_VEHICLE=NAME every
// topic of a process is NAME/flight/...; without it the names are the plain flight/... ones.
//
// VehicleNamespace.TwoStacksOnOneDomainDoNotHearEachOther: three pairs of participants on one
// domain (vehicle "alpha", vehicle "bravo", no namespace), each pair a writer and a reader of
// flight/plant_truth as a process would make them. Each reader matches only its own writer and
// receives only its own vehicle's samples; a reader_in() of another vehicle's namespace (what
// flight-sitl and a relay do) hears that vehicle.
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "flight/dds/domain_lease.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/topics.hpp"
#include "flight/dds/wait.hpp"
#include "flight/msg/PlantTruthPubSubTypes.h"

namespace {

namespace fm = flight::msg;
using flight::dds::Participant;
using flight::dds::QosKind;
using namespace std::chrono_literals;

// A participant as a process started with FLIGHT_VEHICLE=vehicle ("" : unset) makes it.
std::unique_ptr<Participant> participant_as(int domain, const std::string& vehicle, const std::string& name) {
  if (vehicle.empty()) unsetenv("FLIGHT_VEHICLE");
  else setenv("FLIGHT_VEHICLE", vehicle.c_str(), 1);
  std::string err;
  auto p = Participant::create(domain, name, err);
  unsetenv("FLIGHT_VEHICLE");
  EXPECT_TRUE(p) << err;
  return p;
}

struct Heard {
  std::mutex m;
  std::set<uint32_t> markers;  // seq of every sample received
  void add(const fm::PlantTruth& t) {
    std::lock_guard<std::mutex> l(m);
    markers.insert(t.seq());
  }
  std::set<uint32_t> get() {
    std::lock_guard<std::mutex> l(m);
    return markers;
  }
};

}  // namespace

TEST(VehicleNamespace, NamesWithoutANamespaceAreUnchanged) {
  namespace topic = flight::dds::topic;
  EXPECT_EQ(topic::scoped("", topic::plant_truth), "flight/plant_truth");
  EXPECT_EQ(topic::scoped("v1", topic::plant_truth), "v1/flight/plant_truth");
  EXPECT_EQ(flight::dds::formation_vehicle(0), "v0");
  EXPECT_EQ(flight::dds::check_vehicle_name("v0"), "");
  EXPECT_EQ(flight::dds::check_vehicle_name("uav_3-b"), "");
  EXPECT_NE(flight::dds::check_vehicle_name(""), "");
  EXPECT_NE(flight::dds::check_vehicle_name("a/b"), "");  // would make a deeper namespace
  EXPECT_NE(flight::dds::check_vehicle_name("-x"), "");
  EXPECT_NE(flight::dds::check_vehicle_name(std::string(33, 'a')), "");
}

TEST(VehicleNamespace, AScopedNameSplitsBackIntoVehicleAndTopic) {
  namespace topic = flight::dds::topic;
  const auto a = topic::split_scoped("v1/flight/plant_truth");
  EXPECT_EQ(a.vehicle, "v1");
  EXPECT_EQ(a.topic, "flight/plant_truth");
  const auto b = topic::split_scoped("flight/plant_truth");
  EXPECT_EQ(b.vehicle, "");
  EXPECT_EQ(b.topic, "flight/plant_truth");
  // Not ours: unchanged, no vehicle.
  for (const char* other : {"a/b/flight/x", "/flight/x", "rt/chatter", "v1/flightx"}) {
    EXPECT_EQ(topic::split_scoped(other).vehicle, "") << other;
    EXPECT_EQ(topic::split_scoped(other).topic, other);
  }
}

TEST(VehicleNamespace, ABadVehicleNameIsRefused) {
  setenv("FLIGHT_VEHICLE", "no such/name", 1);
  std::string err;
  auto p = Participant::create(0, "bad", err);
  unsetenv("FLIGHT_VEHICLE");
  EXPECT_FALSE(p);
  EXPECT_NE(err.find("FLIGHT_VEHICLE"), std::string::npos) << err;
}

TEST(VehicleNamespace, TwoStacksOnOneDomainDoNotHearEachOther) {
  flight::dds::DomainLease lease(10, 39);
  ASSERT_GE(lease.domain(), 0) << "no free DDS domain in 10..39";
  const int domain = lease.domain();
  const std::string names[3] = {"alpha", "bravo", ""};
  std::unique_ptr<Participant> pub[3], sub[3];
  std::unique_ptr<flight::dds::Writer<fm::PlantTruth>> w[3];
  std::unique_ptr<flight::dds::Reader<fm::PlantTruth>> r[3];
  Heard heard[3];
  std::string err;
  for (int i = 0; i < 3; ++i) {
    pub[i] = participant_as(domain, names[i], "ns-test-writer");
    sub[i] = participant_as(domain, names[i], "ns-test-reader");
    ASSERT_TRUE(pub[i] && sub[i]);
    EXPECT_EQ(pub[i]->vehicle(), names[i]);
    w[i] = pub[i]->writer<fm::PlantTruth, fm::PlantTruthPubSubType>(flight::dds::topic::plant_truth, QosKind::lockstep, err);
    r[i] = sub[i]->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(
        flight::dds::topic::plant_truth, QosKind::lockstep, [&heard, i](const fm::PlantTruth& t) { heard[i].add(t); }, err);
    ASSERT_TRUE(w[i] && r[i]) << err;
  }
  // One more reader, unnamespaced itself, that asks for alpha's topic by name (flight-sitl's way).
  Heard into_alpha;
  auto r_alpha = sub[2]->reader_in<fm::PlantTruth, fm::PlantTruthPubSubType>(
      "alpha", flight::dds::topic::plant_truth, QosKind::lockstep, [&](const fm::PlantTruth& t) { into_alpha.add(t); }, err);
  ASSERT_TRUE(r_alpha) << err;

  ASSERT_TRUE(flight::dds::wait_until(
      [&] { return r[0]->matched() >= 1 && r[1]->matched() >= 1 && r[2]->matched() >= 1 && r_alpha->matched() >= 1; }, 15s));
  // Give discovery time to make any wrong match too before judging the counts.
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(r[0]->matched(), 1);
  EXPECT_EQ(r[1]->matched(), 1);
  EXPECT_EQ(r[2]->matched(), 1);
  EXPECT_EQ(w[0]->matched(), 2);  // alpha's own reader and the reader_in("alpha")
  EXPECT_EQ(w[1]->matched(), 1);
  EXPECT_EQ(w[2]->matched(), 1);

  for (uint32_t k = 0; k < 5; ++k)
    for (int i = 0; i < 3; ++i) {
      fm::PlantTruth t;
      t.seq(100 * static_cast<uint32_t>(i + 1) + k);  // 10x: alpha, 20x: bravo, 30x: none
      t.stamp_ns(k);
      ASSERT_TRUE(w[i]->write(t));
    }
  ASSERT_TRUE(flight::dds::wait_until(
      [&] {
        return heard[0].get().size() >= 5 && heard[1].get().size() >= 5 && heard[2].get().size() >= 5 &&
               into_alpha.get().size() >= 5;
      },
      10s));
  std::this_thread::sleep_for(300ms);
  for (int i = 0; i < 3; ++i) {
    const auto got = heard[i].get();
    EXPECT_EQ(got.size(), 5u) << "reader " << i;
    for (uint32_t mk : got) EXPECT_EQ(mk / 100, static_cast<uint32_t>(i + 1)) << "reader of '" << names[i] << "' heard " << mk;
  }
  for (uint32_t mk : into_alpha.get()) EXPECT_EQ(mk / 100, 1u) << mk;
  sub[2]->close(r_alpha);
  for (int i = 0; i < 3; ++i) {
    sub[i]->close(r[i]);
    pub[i]->close(w[i]);
  }
}
