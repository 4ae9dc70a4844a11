#pragma once
// The three kinds of stream and their QoS:
//  sensor   best-effort, keep-last 4, volatile: a late sample is worth less than the next one
//  command  reliable, keep-last 32, volatile: actuator commands, status
//  request  reliable, transient-local, keep-last 16: flightctl's requests and flightd's replies.
//           A writer matches a new reader a moment after the reader matched it; transient-local
//           history delivers a reply written in that moment instead of losing it.
//  lockstep reliable, transient-local, keep-all: every stream when the simulator owns time, so
//           that no step is ever lost (a lost step would stall the loop) and a process that
//           matches late still gets what was sent before it joined.
//  lockstep_join  lockstep, volatile (readers only): a process that joins a flight in progress
//           (a flightd restarted in flight) takes what is sent from now on, not the history
//           from the first step, which it would mistake for the present.
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace flight::dds {

enum class QosKind { sensor, command, request, lockstep, lockstep_join };

eprosima::fastdds::dds::DataWriterQos writer_qos(QosKind k);
eprosima::fastdds::dds::DataReaderQos reader_qos(QosKind k);

}  // namespace flight::dds
