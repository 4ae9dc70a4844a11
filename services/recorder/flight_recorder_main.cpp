// flight-recorder: records flight topics into MCAP (CDR payloads, OMG IDL schemas), and reads
// recordings back: info, export --csv, recover.
//
// Subscriptions: every topic of topic_table.cpp matching --topics (default flight/*), in this
// process's vehicle namespace (FLIGHT_VEHICLE) or in each of --vehicles (one file for a formation).
// Threads: DDS listener threads serialize each sample and push it to a bounded queue; one writer
// thread owns the file. Exit codes: 0 ok, 1 bad or unreadable recording, 2 config, 4 DDS, 5 disk, 6 recorded with
// samples missing (dropped from a full queue, or gaps in a writer's numbers).
#include <fnmatch.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/rec/mcap_writer.hpp"
#include "gap_tracker.hpp"
#include "idl_texts.hpp"
#include "loss_injection.hpp"
#include "recording_tools.hpp"
#include "repeat_filter.hpp"
#include "sample_queue.hpp"
#include "topic_table.hpp"

using namespace flight::recorder;

namespace {
std::atomic<bool> g_stop{false};

bool read_text(const std::string& path, std::string& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), {});
  return !f.bad();
}

struct RecordArgs {
  std::string out, compression = "zstd", model, controller, params;
  std::vector<std::string> topics{"flight/*"}, metadata, vehicles;
  int domain = 0;
  int rt_priority = 0;
  bool lockstep = false, discard = false;
  double chunk_seconds = 1.0;
  size_t queue = 65536;
};

// One topic of one vehicle, and the channel it is written to.
struct Stream {
  const TopicType* type;
  std::string vehicle, channel_topic;
  uint16_t channel = 0;
};

double process_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
}

// One subscription per stream, with the QoS its writers use in this time mode; the sink of stream
// i from make_sink(i) (an empty sink drops the samples). False, with err, when one fails.
bool subscribe_all(flight::dds::Participant& p, const std::vector<Stream>& streams, bool lockstep,
                   const std::function<RawSink(size_t)>& make_sink, std::vector<std::unique_ptr<Subscription>>& subs,
                   std::string& err) {
  for (size_t i = 0; i < streams.size(); ++i) {
    const auto& st = streams[i];
    auto s = st.type->subscribe(p, st.vehicle, lockstep ? st.type->lockstep_qos : st.type->realtime_qos, make_sink(i), err);
    if (!s) return false;
    subs.push_back(std::move(s));
  }
  return true;
}

// --discard: the same readers with the same QoS, every sample taken and dropped. What this costs
// is Fast DDS's part of recording, the floor under the recorder's own CPU (bench_recorder.sh
// runs both on the same flight).
int discard(const RecordArgs& a, const std::vector<Stream>& streams) {
  std::string err;
  flight::dds::stop_on_signals(g_stop);
  auto participant = flight::dds::Participant::create(flight::dds::domain_id(a.domain), "flight-recorder", err);
  if (!participant) {
    spdlog::error("{}", err);
    return 4;
  }
  std::vector<std::unique_ptr<Subscription>> subs;
  if (!subscribe_all(*participant, streams, a.lockstep, [](size_t) { return RawSink{}; }, subs, err)) {
    spdlog::error("{}", err);
    return 4;
  }
  spdlog::info("discarding {} topics (baseline: nothing is written)", streams.size());
  const auto wall0 = std::chrono::steady_clock::now();
  while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  for (auto& s : subs) s->close();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu_s = process_cpu_s();
  spdlog::info("{} messages discarded", discarded_samples());
  spdlog::info("cpu {:.2f} s in {:.2f} s: {:.1f} % of one core; {:.0f} messages/s", cpu_s, wall_s,
               wall_s > 0 ? 100.0 * cpu_s / wall_s : 0.0, wall_s > 0 ? static_cast<double>(discarded_samples()) / wall_s : 0.0);
  return 0;
}

int record(const RecordArgs& a) {
  if (!(a.chunk_seconds > 0.0) || a.chunk_seconds > 3600.0) {
    spdlog::error("--chunk-seconds must be in (0, 3600]");
    return 2;
  }
  flight::rec::WriterOptions opts;
  if (a.compression.empty() || !flight::rec::parse_compression(a.compression, opts.compression)) {
    spdlog::error("--compression must be zstd, lz4 or none, not '{}'", a.compression);
    return 2;
  }
  flight::rec::StringMap user;
  for (const auto& kv : a.metadata) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      spdlog::error("--metadata wants KEY=VALUE, got '{}'", kv);
      return 2;
    }
    user[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  std::vector<const TopicType*> selected;
  for (const auto& t : topic_table())
    for (const auto& pat : a.topics)
      if (fnmatch(pat.c_str(), t.topic.c_str(), 0) == 0) {
        selected.push_back(&t);
        break;
      }
  if (selected.empty()) {
    spdlog::error("--topics matches no known topic");
    return 2;
  }
  std::vector<std::string> vehicles = a.vehicles;
  if (vehicles.empty()) vehicles.push_back(flight::dds::vehicle_namespace());
  for (const auto& v : a.vehicles)
    if (auto why = flight::dds::check_vehicle_name(v); !why.empty()) {
      spdlog::error("--vehicles: {}", why);
      return 2;
    }
  // What is recorded: each selected topic in each vehicle's namespace, one channel each.
  std::vector<Stream> streams;
  for (const auto& v : vehicles)
    for (const auto* t : selected) streams.push_back({t, v, flight::dds::topic::scoped(v, t->topic)});
  if (a.discard) return discard(a, streams);
  if (a.out.empty()) {
    spdlog::error("--out FILE is required (or --discard)");
    return 2;
  }
  flight::rec::StringMap vehicle, controller;
  if (!a.model.empty()) {
    std::string text;
    if (!read_text(a.model, text)) {
      spdlog::error("cannot read model file {}", a.model);
      return 2;
    }
    vehicle = {{"path", a.model}, {"text", text}};
  }
  if (!a.controller.empty()) controller["name"] = a.controller;
  if (!a.params.empty()) {
    std::string text;
    if (!read_text(a.params, text)) {
      spdlog::error("cannot read params file {}", a.params);
      return 2;
    }
    controller["params_path"] = a.params;
    controller["params"] = text;
  }

  opts.chunk_duration_ns = static_cast<uint64_t>(a.chunk_seconds * 1e9);
  opts.library = std::string("flight-recorder ") + FLIGHT_VERSION;
  flight::rec::McapWriter w;
  if (auto e = w.open(a.out, opts); !e.empty()) {
    spdlog::error("{}", e);
    return 5;
  }
  std::map<std::string, uint16_t> schema_ids;
  for (auto& st : streams) {
    const auto* t = st.type;
    if (!schema_ids.count(t->type)) {
      const auto it = idl_texts().find(t->type);
      schema_ids[t->type] = w.add_schema(t->schema_name, "omgidl", it == idl_texts().end() ? "" : it->second);
    }
    // The channel is named as the topic is on the wire: in the vehicle's namespace, if any.
    st.channel = w.add_channel(schema_ids[t->type], st.channel_topic, "cdr", {{"qos", a.lockstep ? "lockstep" : "realtime"}});
  }
  const int domain = flight::dds::domain_id(a.domain);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  w.add_metadata("flight", {{"software_version", FLIGHT_VERSION},
                            {"recorder", "flight-recorder"},
                            {"time_mode", a.lockstep ? "lockstep" : "realtime"},
                            {"log_time", a.lockstep ? "simulated time: a lockstep stream's own stamp_ns; other topics the newest such "
                                                      "stamp at their receipt, ns"
                                                    : "CLOCK_MONOTONIC at receipt, ns"},
                            {"publish_time", "the message's stamp_ns (simulated time in lockstep)"},
                            {"dds_domain", std::to_string(domain)}});
  if (!vehicle.empty()) w.add_metadata("vehicle_model", vehicle);
  if (!controller.empty()) w.add_metadata("controller", controller);
  if (!user.empty()) w.add_metadata("user", user);
  if (!w.error().empty()) {
    spdlog::error("{}", w.error());
    return 5;
  }

  std::string err;
  flight::dds::stop_on_signals(g_stop);
  // Real time: Fast DDS's threads (discovery, delivery) at SCHED_FIFO, so that a loaded machine
  // does not delay the match with a writer until its first samples are gone; the writer thread,
  // which compresses, goes back to SCHED_OTHER below.
  if (a.rt_priority > 0 && !a.lockstep)
    flight::dds::run_process_in_real_time(
        {a.rt_priority, [](bool ok, const std::string& m) { ok ? spdlog::info("{}", m) : spdlog::warn("{}", m); }});
  auto participant = flight::dds::Participant::create(domain, "flight-recorder", err);
  if (!participant) {
    spdlog::error("{}", err);
    return 4;
  }
  SampleQueue queue(a.queue, a.lockstep ? LogClock::simulated : LogClock::monotonic);
  std::vector<GapTracker> gaps(streams.size());
  const LossInjection lose = LossInjection::from_env();
  const auto slow = std::chrono::microseconds(slow_delivery_us());
  if (lose.count) spdlog::warn("fault injection: samples of {} from the {}th on are thrown away", lose.topic, lose.from);
  if (slow.count()) spdlog::warn("fault injection: every delivery takes {} us longer", slow.count());
  std::vector<std::unique_ptr<Subscription>> subs;
  auto queue_sink = [&](size_t i) -> RawSink {
    const uint16_t ch = streams[i].channel;
    // The lockstep streams are stamped with simulated time; status, requests and motor feedback
    // are not stepped, so they take the simulated time at their receipt instead.
    const bool sim_stamped = a.lockstep && streams[i].type->lockstep_qos == flight::dds::QosKind::lockstep;
    const bool by_step = a.lockstep && streams[i].type->one_per_step;
    const LossInjection* lost = lose.active_on(streams[i].channel_topic) ? &lose : nullptr;
    return [&queue, &tracker = gaps[i], ch, sim_stamped, by_step, lost, slow, received = uint64_t{0}](
               const SampleMeta& m, const uint8_t* d, size_t n) mutable {
      if (slow.count()) std::this_thread::sleep_for(slow);
      if (lost && lost->loses(++received)) return;
      tracker.see(m.writer, m.dds_seq, by_step ? m.step : -1, m.stamp_ns);
      queue.push(ch, m.stamp_ns, d, n, sim_stamped);
    };
  };
  if (!subscribe_all(*participant, streams, a.lockstep, queue_sink, subs, err)) {
    spdlog::error("{}", err);
    return 4;
  }

  std::atomic<bool> writer_done{false}, disk_failed{false};
  std::string disk_error;
  uint64_t repeats = 0;        // the writer thread's until it is joined
  double writer_cpu_s = 0.0;   // likewise
  std::thread writer([&] {
    if (a.rt_priority > 0) {
      sched_param other{};
      pthread_setschedparam(pthread_self(), SCHED_OTHER, &other);
    }
    struct AtExit {
      double& out;
      ~AtExit() {
        rusage ru{};
        getrusage(RUSAGE_THREAD, &ru);
        out = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
              static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
      }
    } at_exit{writer_cpu_s};
    std::vector<Sample> batch;
    RepeatFilter filter(streams.size());
    while (true) {
      const bool last = writer_done.load();
      batch.clear();
      queue.pop_all(batch, std::chrono::milliseconds(50));
      for (auto& s : batch) {
        if (filter.is_repeat(s.channel, s.data)) {
          ++repeats;
          continue;
        }
        if (!w.write(s.channel, s.log_ns, s.publish_ns, s.data.data(), s.data.size()).empty()) break;
        filter.remember(s.channel, s.data);
      }
      w.tick(SampleQueue::now_ns());
      if (!w.error().empty()) {
        disk_error = w.error();
        disk_failed = true;
        g_stop = true;
        return;
      }
      if (last && batch.empty()) return;
    }
  });
  spdlog::info("recording {} topics{} to {} ({}, {} s chunks)", streams.size(),
               a.vehicles.empty() ? "" : " of " + std::to_string(vehicles.size()) + " vehicles", a.out, a.compression,
               a.chunk_seconds);
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<int> was_matched(subs.size(), 0);
  while (!g_stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    // A publisher that goes away is said once, not silently recorded as a gap.
    for (size_t i = 0; i < subs.size(); ++i) {
      const int n = subs[i]->matched();
      if (n == 0 && was_matched[i] > 0) spdlog::warn("{}: no publisher any more (recording continues)", streams[i].channel_topic);
      else if (n > 0 && was_matched[i] == 0) spdlog::info("{}: {} publisher(s) matched", streams[i].channel_topic, n);
      was_matched[i] = n;
    }
  }
  // What the readers hold is what their writers were told had arrived (flight-sitl stops the
  // publishers first, and they wait for our acknowledgments): deliver it before the readers go,
  // and count what cannot be (within 4 s: flight-recorder.service is killed 5 s after its
  // SIGINT). No callback may run once the queue's owner goes: close the readers, then drain the
  // queue.
  const auto drain_until = std::chrono::steady_clock::now() + std::chrono::seconds(4);
  for (size_t i = 0; i < subs.size(); ++i) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(drain_until - std::chrono::steady_clock::now());
    if (const uint64_t n = subs[i]->drain(std::max(left, std::chrono::milliseconds(0)))) {
      spdlog::error("{}: {} samples received but never delivered before the recorder stopped", streams[i].channel_topic, n);
      gaps[i].lose(n);
    }
  }
  for (auto& s : subs) s->close();
  GapStats all;
  flight::rec::StringMap per_channel;
  for (size_t i = 0; i < streams.size(); ++i) {
    const GapStats g = gaps[i].stats();
    all.gaps += g.gaps;
    all.lost += g.lost;
    if (g.samples == 0) continue;
    per_channel[streams[i].channel_topic] = "samples=" + std::to_string(g.samples) + " writers=" + std::to_string(g.writers) +
                                            " gaps=" + std::to_string(g.gaps) + " lost=" + std::to_string(g.lost);
    if (g.gaps)
      spdlog::error("{}: {} samples lost in {} gaps (the first before the sample stamped {} ns)", streams[i].channel_topic, g.lost,
                    g.gaps, g.first_gap_stamp_ns);
  }
  writer_done = true;
  writer.join();
  if (repeats) spdlog::info("dropped {} repeated lockstep messages (steps the simulator sent again)", repeats);
  if (!disk_failed) {
    // At the end of the data section, where a reader finds what the recorder left out.
    w.close_chunk();
    w.add_metadata("recorder_stats", {{"messages", std::to_string(w.stats().messages)},
                                      {"queue_dropped", std::to_string(queue.dropped())},
                                      {"repeats_dropped", std::to_string(repeats)},
                                      {"gaps", std::to_string(all.gaps)},
                                      {"lost", std::to_string(all.lost)}});
    // Per channel, what its writers numbered and what of it never came.
    w.add_metadata("recorder_gaps", per_channel);
  }
  const auto e = disk_failed ? disk_error : w.close();
  const auto& st = w.stats();
  if (!e.empty()) {
    // Everything in complete chunks is on disk; say how to get it back.
    spdlog::error("{} ({} messages written before it; the flight was not affected; `flight-recorder recover {} OUT` keeps "
                  "every complete chunk)",
                  e, st.messages, a.out);
    return 5;
  }
  // CPU of the whole process (listener threads included) over the recording's wall time.
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu_s = process_cpu_s();
  spdlog::info("{}: {} messages, {} chunks, {} bytes, {} dropped, {} repeats dropped, {} lost in {} gaps", a.out, st.messages,
               st.chunks, st.bytes, queue.dropped(), repeats, all.lost, all.gaps);
  spdlog::info("cpu {:.2f} s in {:.2f} s: {:.1f} % of one core; {:.0f} bytes/s, {:.0f} messages/s", cpu_s, wall_s,
               wall_s > 0 ? 100.0 * cpu_s / wall_s : 0.0, wall_s > 0 ? static_cast<double>(st.bytes) / wall_s : 0.0,
               wall_s > 0 ? static_cast<double>(st.messages) / wall_s : 0.0);
  // Where it goes: the writer thread (queue, repeat check, chunks, compression, writes), our
  // listener callbacks (serialize, queue; their wall time, an upper bound on their CPU), and the
  // rest (Fast DDS's receive and event threads).
  const double cb_s = static_cast<double>(listener_busy_ns()) * 1e-9;
  spdlog::info("cpu split: writer thread {:.2f} s, listener callbacks {:.2f} s, Fast DDS and the rest {:.2f} s", writer_cpu_s,
               cb_s, cpu_s - writer_cpu_s - cb_s);
  return queue.dropped() || all.gaps ? 6 : 0;
}
}  // namespace

int main(int argc, char** argv) {
  spdlog::set_pattern("flight-recorder [%l] %v");
  // `flight-recorder --out f.mcap` means `flight-recorder record --out f.mcap`.
  std::vector<std::string> args(argv, argv + argc);
  if (args.size() == 1 || (args[1].rfind("-", 0) == 0 && args[1] != "-h" && args[1] != "--help"))
    args.insert(args.begin() + 1, "record");
  std::vector<char*> av;
  for (auto& s : args) av.push_back(s.data());

  CLI::App app{"flight-recorder: record flight topics to MCAP, and read recordings"};
  app.require_subcommand(1);
  RecordArgs ra;
  auto* rec = app.add_subcommand("record", "record topics until SIGINT/SIGTERM (the default subcommand)");
  rec->add_option("--out,-o", ra.out, "MCAP file to write (required unless --discard)");
  rec->add_flag("--discard", ra.discard,
                "subscribe as for recording but drop every sample and write nothing: the Fast DDS baseline of the recorder's CPU");
  rec->add_option("--domain", ra.domain, "DDS domain id (FLIGHT_DOMAIN_ID overrides)");
  rec->add_option("--rt-priority", ra.rt_priority,
                  "real time: Fast DDS's threads at this SCHED_FIFO priority (the writer thread stays SCHED_OTHER); 0: none")
      ->check(CLI::Range(0, 98));
  rec->add_flag("--lockstep", ra.lockstep, "subscribe with the lockstep QoS (reliable, transient-local)");
  rec->add_option("--topics", ra.topics, "topic names or glob patterns")->capture_default_str();
  rec->add_option("--vehicles", ra.vehicles,
                  "record these vehicle namespaces (a formation: v0 v1 ...), each topic as NAME/flight/...; default: "
                  "FLIGHT_VEHICLE's, or none");
  rec->add_option("--chunk-seconds", ra.chunk_seconds, "longest span of one chunk: at most this much is lost on a crash")
      ->capture_default_str();
  rec->add_option("--compression", ra.compression, "chunk compression: zstd, lz4 (LZ4 frames: cheaper, larger) or none")->capture_default_str();
  rec->add_option("--metadata", ra.metadata, "KEY=VALUE stored in the 'user' metadata record");
  rec->add_option("--model", ra.model, "vehicle model file, stored in the recording");
  rec->add_option("--controller", ra.controller, "controller name, stored in the recording");
  rec->add_option("--params", ra.params, "controller parameters file, stored in the recording");
  rec->add_option("--queue", ra.queue, "samples held for the writer thread before dropping")->capture_default_str();
  std::string in, out, dir;
  auto* rcv = app.add_subcommand("recover", "rewrite a cut-off recording into a complete one");
  rcv->add_option("IN", in)->required();
  rcv->add_option("OUT", out)->required();
  auto* inf = app.add_subcommand("info", "topics, counts, rates, duration, gaps");
  inf->add_option("FILE", in)->required();
  auto* exp = app.add_subcommand("export", "one CSV per topic");
  exp->add_option("FILE", in)->required();
  exp->add_option("--csv", dir, "output directory")->required();
  try {
    app.parse(static_cast<int>(av.size()), av.data());
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (*rec) return record(ra);
  std::string report, e;
  if (*rcv) {
    RecoverReport rr;
    e = recover(in, out, rr);
    if (e.empty()) {
      std::printf("%s: kept %llu complete chunks, %llu messages\n", out.c_str(), static_cast<unsigned long long>(rr.chunks),
                  static_cast<unsigned long long>(rr.messages));
      if (rr.lost_chunks)
        std::printf("lost %llu damaged chunk(s) holding %llu messages%s\n", static_cast<unsigned long long>(rr.lost_chunks),
                    static_cast<unsigned long long>(rr.lost_messages),
                    rr.lost_unknown ? (" (and " + std::to_string(rr.lost_unknown) + " whose count did not survive)").c_str() : "");
      if (!rr.warning.empty()) std::printf("warning: %s\n", rr.warning.c_str());
    }
  } else if (*inf) {
    e = info(in, report);
  } else if (*exp) {
    e = export_csv(in, dir, report);
  }
  if (!e.empty()) {
    std::fprintf(stderr, "flight-recorder: %s\n", e.c_str());
    return 1;
  }
  std::fputs(report.c_str(), stdout);
  return 0;
}
