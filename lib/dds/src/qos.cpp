#include "flight/dds/qos.hpp"

namespace flight::dds {

using namespace eprosima::fastdds::dds;

namespace {
template <typename Qos>
void apply(Qos& q, QosKind k) {
  // Data sharing (Fast DDS's zero-copy delivery between processes, on by default for our
  // fixed-size types) is off: in Fast DDS 2.9 a reader that opens a writer's segment while the
  // host is slow can abort on an assertion in ReaderPool::init_shared_segment, and a reader that
  // restarts next to a running writer may never be fed again — both seen with systemd restarting
  // a process. The shared-memory transport still carries every local sample; our messages are
  // below 1 kB, so the one extra copy is not measurable against the loop period.
  q.data_sharing().off();
  switch (k) {
    case QosKind::sensor:
      q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
      q.durability().kind = VOLATILE_DURABILITY_QOS;
      q.history().kind = KEEP_LAST_HISTORY_QOS;
      q.history().depth = 4;
      break;
    case QosKind::command:
      q.reliability().kind = RELIABLE_RELIABILITY_QOS;
      q.durability().kind = VOLATILE_DURABILITY_QOS;
      q.history().kind = KEEP_LAST_HISTORY_QOS;
      q.history().depth = 32;
      break;
    case QosKind::request:
      q.reliability().kind = RELIABLE_RELIABILITY_QOS;
      q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = KEEP_LAST_HISTORY_QOS;
      q.history().depth = 16;
      break;
    case QosKind::lockstep:
    case QosKind::lockstep_join:
      q.reliability().kind = RELIABLE_RELIABILITY_QOS;
      q.durability().kind = k == QosKind::lockstep ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
      q.history().kind = KEEP_ALL_HISTORY_QOS;
      q.resource_limits().max_samples = 20000;
      q.resource_limits().max_instances = 1;
      q.resource_limits().max_samples_per_instance = 20000;
      break;
  }
}
}  // namespace

DataWriterQos writer_qos(QosKind k) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  apply(q, k);
  if (k == QosKind::lockstep || k == QosKind::lockstep_join) q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
  // A sample a reader missed (its shared-memory port full while it was busy) is sent again when
  // the reader answers a heartbeat. Fast DDS's default period, 3 s, made a writer at the end of
  // its process wait up to 6 s for the last acknowledgments (~Participant); at 100 ms the repair
  // takes a tenth of a second, for one small message per writer and period.
  if (k != QosKind::sensor) q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  return q;
}

DataReaderQos reader_qos(QosKind k) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  apply(q, k);
  return q;
}

}  // namespace flight::dds
