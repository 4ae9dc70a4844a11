// flight-test-dds-echo DOMAIN: the far end of dds_roundtrip_test. For each of the ten IDL types it
// subscribes to "test/<Type>" and republishes every sample it receives, unchanged, on
// "test/<Type>/echo" (QosKind::command, reliable), until SIGTERM or SIGINT; then it tears down and
// exits 0. Exit 1: bad arguments or a DDS entity that could not be created (the reason on stderr).
//
// The echo runs in a process of its own so that the round trip crosses a real process boundary
// (discovery, SHM/UDP transport, CDR both ways), not an intra-process shortcut.
#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "flight/dds/participant.hpp"
#include "flight/dds/qos.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ControlReplyPubSubTypes.h"
#include "flight/msg/ControlRequestPubSubTypes.h"
#include "flight/msg/ControllerStatusPubSubTypes.h"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/MocapPosePubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/msg/SetpointPubSubTypes.h"
#include "flight/msg/StateEstimatePubSubTypes.h"

namespace {

using flight::dds::Participant;
using flight::dds::QosKind;

// "flight::msg::ImuSample" -> "ImuSample": the topic names use the bare type name.
template <typename PubSub>
std::string short_type_name() {
  PubSub ps;
  const std::string full = ps.getName();
  const auto pos = full.rfind("::");
  return pos == std::string::npos ? full : full.substr(pos + 2);
}

class EchoBase {
 public:
  virtual ~EchoBase() = default;
  virtual void close(Participant& p) = 0;
};

template <typename PubSub>
class Echo final : public EchoBase {
 public:
  using T = typename PubSub::type;

  bool open(Participant& p, std::string& err) {
    const std::string name = short_type_name<PubSub>();
    // Writer first: the reader's callback uses it from the moment the reader exists.
    writer_ = p.writer<T, PubSub>("test/" + name + "/echo", QosKind::command, err);
    if (!writer_) return false;
    auto* w = writer_.get();
    reader_ = p.reader<T, PubSub>("test/" + name, QosKind::command,
                                  [w](const T& sample) { w->write(sample); }, err);
    return reader_ != nullptr;
  }
  void close(Participant& p) override {
    p.close(reader_);  // first, so that no callback can reach a deleted writer
    p.close(writer_);
  }

 private:
  std::unique_ptr<flight::dds::Writer<T>> writer_;
  std::unique_ptr<flight::dds::Reader<T>> reader_;
};

template <typename PubSub>
bool add(Participant& p, std::vector<std::unique_ptr<EchoBase>>& echoes, std::string& err) {
  auto e = std::make_unique<Echo<PubSub>>();
  if (!e->open(p, err)) return false;
  echoes.push_back(std::move(e));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DOMAIN_ID\n", argv[0]);
    return 1;
  }
  char* end = nullptr;
  const long domain = std::strtol(argv[1], &end, 10);
  if (end == argv[1] || *end != '\0') {
    std::fprintf(stderr, "flight-test-dds-echo: '%s' is not a domain id\n", argv[1]);
    return 1;
  }

  // A test that dies without its TearDown must not leave the echo running forever.
  const pid_t parent = getppid();
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) return 0;

  // Block the stop signals before Fast DDS starts its threads (they inherit the mask), then wait for
  // one synchronously on the main thread: no async handler, no flag polling.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);

  std::string err;
  auto participant = Participant::create(static_cast<int>(domain), "flight-test-dds-echo", err);
  if (!participant) {
    std::fprintf(stderr, "flight-test-dds-echo: %s\n", err.c_str());
    return 1;
  }
  namespace m = flight::msg;
  std::vector<std::unique_ptr<EchoBase>> echoes;
  const bool ok = add<m::ImuSamplePubSubType>(*participant, echoes, err) &&
                  add<m::MocapPosePubSubType>(*participant, echoes, err) &&
                  add<m::StateEstimatePubSubType>(*participant, echoes, err) &&
                  add<m::SetpointPubSubType>(*participant, echoes, err) &&
                  add<m::ActuatorCommandPubSubType>(*participant, echoes, err) &&
                  add<m::MotorFeedbackPubSubType>(*participant, echoes, err) &&
                  add<m::PlantTruthPubSubType>(*participant, echoes, err) &&
                  add<m::ControllerStatusPubSubType>(*participant, echoes, err) &&
                  add<m::ControlRequestPubSubType>(*participant, echoes, err) &&
                  add<m::ControlReplyPubSubType>(*participant, echoes, err);
  int rc = 0;
  if (!ok) {
    std::fprintf(stderr, "flight-test-dds-echo: %s\n", err.c_str());
    rc = 1;
  } else {
    int sig = 0;
    while (sigwait(&stop, &sig) != 0) {
    }
  }
  for (auto& e : echoes) e->close(*participant);
  echoes.clear();
  participant.reset();
  return rc;
}
