// flight-can-check: reads a candump log (candump -L) of a flight through CAN and checks every
// frame against the DroneCAN rules: 29-bit message IDs from the expected nodes, tail bytes,
// toggles, transfer IDs that advance by one per transfer and source, multi-frame CRCs (with a
// table-driven CRC written apart from the library's bitwise one, so that a shared mistake does
// not pass itself), command values within the calibration, and the rates of each message.
// Prints PASS/FAIL lines, a bus load table, and exits 0 only when every check passed.
//
// --lockstep-rate HZ: the capture is of a lockstep flight at that step rate. Every RawCommand
// transfer is then one step, so simulated time is counted in transfers and the rates are judged
// per simulated second (the wall clock says only how fast the machine was); and since the ESCs
// send at most one Status per step, after its RawCommand, no ESC may run ahead of the steps: its
// Status count never exceeds the RawCommands seen so far by more than one. (One, because a
// capture is not strictly causal across senders: the kernel hands a frame to each socket in
// turn, so the simulator can read a RawCommand and answer with Status before candump has been
// given that RawCommand; a 2-CPU guest showed it once in a thousand steps.)
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <cmath>

#include <CLI/CLI.hpp>

#include "flight/can/bus_load.hpp"
#include "flight/can/messages.hpp"
#include "flight/can/transfer.hpp"

using namespace flight::can;
namespace dc = flight::can::dronecan;

namespace {
struct LoggedFrame {
  double t;
  CanFrame f;
};

bool parse_line(const std::string& line, LoggedFrame& out) {
  // (1700000000.123456) vcan0 0A040664#FF7FFFF0000000C0
  double t = 0;
  char ifname[32], rest[64];
  if (std::sscanf(line.c_str(), "(%lf) %31s %63s", &t, ifname, rest) != 3) return false;
  const std::string r(rest);
  const auto hash = r.find('#');
  if (hash == std::string::npos) return false;
  const std::string id = r.substr(0, hash), data = r.substr(hash + 1);
  if (data.size() % 2 || data.size() > 16 || (id.size() != 8 && id.size() != 3)) return false;
  out.t = t;
  out.f = CanFrame{};
  out.f.extended = id.size() == 8;
  out.f.id = static_cast<uint32_t>(std::stoul(id, nullptr, 16));
  out.f.len = static_cast<uint8_t>(data.size() / 2);
  for (size_t i = 0; i < out.f.len; ++i) out.f.data[i] = static_cast<uint8_t>(std::stoul(data.substr(2 * i, 2), nullptr, 16));
  return true;
}

uint16_t table_crc(uint64_t signature, const std::vector<uint8_t>& payload) {
  static uint16_t table[256];
  static bool init = false;
  if (!init) {
    for (int i = 0; i < 256; ++i) {
      uint16_t c = static_cast<uint16_t>(i << 8);
      for (int b = 0; b < 8; ++b) c = static_cast<uint16_t>(c & 0x8000 ? (c << 1) ^ 0x1021 : c << 1);
      table[i] = c;
    }
    init = true;
  }
  uint16_t crc = 0xFFFF;
  auto add = [&](uint8_t byte) { crc = static_cast<uint16_t>((crc << 8) ^ table[((crc >> 8) ^ byte) & 0xFF]); };
  for (int i = 0; i < 8; ++i) add(static_cast<uint8_t>(signature >> (8 * i)));
  for (uint8_t b : payload) add(b);
  return crc;
}

struct Check {
  explicit Check(std::string n) : name(std::move(n)) {}
  std::string name;
  uint64_t failures = 0, checked = 0;
  std::string first_failure;
  void fail(const std::string& why) {
    if (!failures++) first_failure = why;
  }
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-can-check: check a candump log of a flight through CAN"};
  std::string log_path;
  int motors_node = 100, esc_first = 20, escs = 4;
  double max_speed = 900, bitrate = 1e6, lockstep_rate = 0, status_rate = 100;
  app.add_option("log", log_path, "candump -L log file")->required();
  app.add_option("--motors-node", motors_node, "flight-motors' node ID")->capture_default_str();
  app.add_option("--esc-first-node", esc_first, "node ID of ESC 0")->capture_default_str();
  app.add_option("--escs", escs, "number of ESCs")->capture_default_str();
  app.add_option("--max-rotor-speed", max_speed, "rotor speed for raw 8191 (the calibration), rad/s")->capture_default_str();
  app.add_option("--bitrate", bitrate, "bus bit rate for the load figure, bit/s")->capture_default_str();
  app.add_option("--lockstep-rate", lockstep_rate, "a lockstep flight's step rate, Hz: rates per simulated second");
  app.add_option("--status-rate", status_rate, "lockstep: the simulated ESCs' Status rate, Hz")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::ifstream in(log_path);
  if (!in) {
    std::cerr << "flight-can-check: cannot read " << log_path << "\n";
    return 2;
  }
  std::vector<LoggedFrame> frames;
  std::string line;
  size_t unparsed = 0;
  while (std::getline(in, line)) {
    LoggedFrame lf;
    if (parse_line(line, lf)) frames.push_back(lf);
    else if (!line.empty()) ++unparsed;
  }
  if (frames.size() < 2) {
    std::cout << "FAIL capture: " << frames.size() << " frames\n";
    return 1;
  }

  Check ids{"identifiers"}, tails{"tail bytes and toggles"}, tids{"transfer IDs"}, crcs{"multi-frame CRCs"},
      values{"RawCommand values"}, status{"ESC Status"}, rates{"message rates"}, steps{"lockstep steps"};
  const bool lockstep = lockstep_rate > 0;
  std::vector<uint64_t> status_seen(escs, 0);  // lockstep: Status of each ESC so far
  std::set<int> nodes{motors_node};
  for (int i = 0; i < escs; ++i) nodes.insert(esc_first + i);

  struct Session {
    bool active = false;
    int tid = -1, last_tid = -1;
    double last_t = 0;  // end of the last complete transfer
    bool toggle = false;
    std::vector<uint8_t> buf;
    uint16_t crc = 0;
  };
  std::map<std::pair<int, int>, Session> sessions;  // (type, source)
  constexpr double kTransferIdTimeoutS = 2.0;
  uint64_t restarted = 0;
  std::map<std::pair<int, int>, int> transfers;
  std::map<int, std::pair<uint64_t, uint64_t>> load;  // type -> frames, bits
  std::vector<int> raw_max(escs, 0);
  uint64_t raw_nonzero = 0, raw_count = 0;
  std::map<int, uint64_t> status_per_index;

  for (const auto& lf : frames) {
    const CanFrame& f = lf.f;
    ++ids.checked;
    const MessageId m = parse_id(f.id);
    if (!f.extended || f.id >= (1u << 29) || m.service || !nodes.count(m.source) || f.len == 0) {
      ids.fail("frame " + std::to_string(ids.checked) + ": id " + std::to_string(f.id) + " source " + std::to_string(m.source));
      continue;
    }
    if (m.type_id != dc::kRawCommand.id && m.type_id != dc::kEscStatus.id && m.type_id != dc::kNodeStatus.id) {
      ids.fail("unexpected data type " + std::to_string(m.type_id));
      continue;
    }
    auto& l = load[m.type_id];
    ++l.first;
    l.second += static_cast<uint64_t>(frame_bits_on_wire(f));

    const uint8_t tail = f.data[f.len - 1];
    const bool start = tail & kTailStart, end = tail & kTailEnd, toggle = tail & kTailToggle;
    const int tid = tail & kTailTransferIdMask;
    Session& s = sessions[{m.type_id, m.source}];
    ++tails.checked;
    std::vector<uint8_t> payload;
    bool complete = false;
    if (start) {
      if (s.active) tails.fail("a new start before the end of the previous transfer");
      if (toggle) tails.fail("start frame with toggle 1");
      if (end) {
        payload.assign(f.data.begin(), f.data.begin() + f.len - 1);
        complete = true;
        s.active = false;
      } else {
        if (f.len != 8) tails.fail("a start frame shorter than 8 bytes");
        s.active = true;
        s.tid = tid;
        s.toggle = true;
        s.crc = static_cast<uint16_t>(f.data[0] | (f.data[1] << 8));
        s.buf.assign(f.data.begin() + 2, f.data.begin() + f.len - 1);
      }
    } else {
      if (!s.active) { tails.fail("a continuation without a start"); continue; }
      if (toggle != s.toggle) tails.fail("toggle did not alternate");
      if (tid != s.tid) tails.fail("transfer ID changed within a transfer");
      s.toggle = !s.toggle;
      s.buf.insert(s.buf.end(), f.data.begin(), f.data.begin() + f.len - 1);
      if (end) {
        s.active = false;
        ++crcs.checked;
        const dc::DataType type = m.type_id == dc::kEscStatus.id ? dc::kEscStatus
                                  : m.type_id == dc::kRawCommand.id ? dc::kRawCommand : dc::kNodeStatus;
        if (table_crc(type.signature, s.buf) != s.crc) crcs.fail("CRC mismatch on a transfer of type " + std::to_string(m.type_id));
        else { payload = s.buf; complete = true; }
      }
    }
    if (!complete) continue;
    ++tids.checked;
    // DroneCAN lets a source's transfer ID start anywhere after the transfer-ID timeout (2 s) of
    // silence: a node that started again (flight-sitl restarts a lockstep start that stalled).
    if (s.last_tid >= 0 && tid != ((s.last_tid + 1) & 31) && lf.t - s.last_t > kTransferIdTimeoutS)
      ++restarted;
    else if (s.last_tid >= 0 && tid != ((s.last_tid + 1) & 31))
      tids.fail("type " + std::to_string(m.type_id) + " from node " + std::to_string(m.source) + ": transfer ID " +
                std::to_string(tid) + " after " + std::to_string(s.last_tid));
    s.last_tid = tid;
    s.last_t = lf.t;
    ++transfers[{m.type_id, m.source}];
    if (m.type_id == dc::kRawCommand.id) {
      ++values.checked;
      dc::RawCommand rc;
      dc::decode(payload.data(), payload.size(), rc);
      if (rc.count != escs || m.source != motors_node) values.fail("RawCommand with " + std::to_string(rc.count) + " values");
      ++raw_count;
      bool any = false;
      for (int i = 0; i < std::min<int>(rc.count, escs); ++i) {
        if (rc.cmd[i] < 0 || rc.cmd[i] > dc::kRawCommandMax) values.fail("raw value " + std::to_string(rc.cmd[i]));
        raw_max[i] = std::max<int>(raw_max[i], rc.cmd[i]);
        any = any || rc.cmd[i] > 0;
      }
      raw_nonzero += any;
    } else if (m.type_id == dc::kEscStatus.id) {
      ++status.checked;
      dc::EscStatus es;
      if (!dc::decode(payload.data(), payload.size(), es)) { status.fail("Status does not decode"); continue; }
      if (es.esc_index != m.source - esc_first) status.fail("ESC index " + std::to_string(es.esc_index) + " from node " + std::to_string(m.source));
      if (es.rpm < 0 || es.rpm * 2 * M_PI / 60 > max_speed * 1.01) status.fail("rpm " + std::to_string(es.rpm));
      ++status_per_index[es.esc_index];
      if (lockstep && es.esc_index < escs) {
        ++steps.checked;
        if (++status_seen[es.esc_index] > raw_count + 1)
          steps.fail("ESC " + std::to_string(es.esc_index) + " sent Status " + std::to_string(status_seen[es.esc_index]) +
                     " after only " + std::to_string(raw_count) + " RawCommands: ahead of the steps");
      }
    }
  }

  const double span = frames.back().t - frames.front().t;
  // Lockstep: one RawCommand per step is the clock.
  const double rate_span = lockstep ? static_cast<double>(raw_count) / lockstep_rate : span;
  // NodeStatus at 1 Hz from every node; Status from every ESC; commands flowing.
  ++rates.checked;
  for (int n : nodes) {
    const double hz = transfers[{dc::kNodeStatus.id, n}] / rate_span;
    if (hz < 0.7 || hz > 1.5) rates.fail("NodeStatus from node " + std::to_string(n) + " at " + std::to_string(hz) + " Hz");
  }
  if (lockstep) {
    // At most one Status per step, so the rate is the step rate when that is the lower.
    const double want = std::min(status_rate, lockstep_rate);
    for (int i = 0; i < escs; ++i) {
      const double hz = static_cast<double>(status_per_index[i]) / rate_span;
      if (std::abs(hz - want) > 0.1 * want)
        rates.fail("Status of ESC " + std::to_string(i) + " at " + std::to_string(hz) + " Hz of simulated time, not " +
                   std::to_string(want));
    }
  }
  for (int i = 0; i < escs; ++i)
    if (status_per_index[i] == 0) rates.fail("no Status from ESC " + std::to_string(i));
  if (raw_nonzero == 0) values.fail("no RawCommand ever spun a motor");
  // The calibration bounds what the driver sends: 8191 is full speed, and a hover needs about half.
  for (int i = 0; i < escs; ++i)
    if (raw_max[i] == 0 || raw_max[i] > dc::kRawCommandMax) values.fail("ESC " + std::to_string(i) + " max raw " + std::to_string(raw_max[i]));

  int failed = 0;
  for (const Check* c : {&ids, &tails, &tids, &crcs, &values, &status, &rates, &steps}) {
    if (c == &steps && !lockstep) continue;
    const bool ok = c->failures == 0 && c->checked > 0;
    failed += !ok;
    std::printf("%s %-24s %8llu checked, %llu failed%s%s\n", ok ? "PASS" : "FAIL", c->name.c_str(),
                static_cast<unsigned long long>(c->checked), static_cast<unsigned long long>(c->failures),
                c->failures ? ": first: " : "", c->first_failure.c_str());
  }
  std::printf("\n%zu frames in %.1f s (%zu lines unparsed); RawCommand transfers %llu (%llu spinning)\n", frames.size(), span,
              unparsed, static_cast<unsigned long long>(raw_count), static_cast<unsigned long long>(raw_nonzero));
  if (restarted)
    std::printf("%llu source(s) started their transfer IDs again after more than 2 s of silence\n",
                static_cast<unsigned long long>(restarted));
  if (lockstep)
    std::printf("lockstep: %llu steps at %.0f Hz = %.1f s simulated in %.1f s of capture (%.2fx real time)\n",
                static_cast<unsigned long long>(raw_count), lockstep_rate, rate_span, span, span > 0 ? rate_span / span : 0.0);
  std::printf("%-12s %10s %12s %9s\n", "type", "frames/s", "bits/s", "load");
  uint64_t tf = 0, tb = 0;
  for (const auto& [type, fb] : load) {
    const char* name = type == dc::kRawCommand.id ? "RawCommand" : type == dc::kEscStatus.id ? "esc.Status" : "NodeStatus";
    const double n = static_cast<double>(fb.first), b = static_cast<double>(fb.second);
    std::printf("%-12s %10.1f %12.0f %8.2f%%\n", name, n / rate_span, b / rate_span, 100.0 * b / rate_span / bitrate);
    tf += fb.first;
    tb += fb.second;
  }
  const double n = static_cast<double>(tf), b = static_cast<double>(tb);
  std::printf("%-12s %10.1f %12.0f %8.2f%%  (of %.0f kbit/s, stuff bits counted%s)\n", "total", n / rate_span,
              b / rate_span, 100.0 * b / rate_span / bitrate, bitrate / 1e3, lockstep ? ", per simulated second" : "");
  std::printf("%s\n", failed ? "CHECK FAILED" : "CHECK OK");
  return failed ? 1 : 0;
}
