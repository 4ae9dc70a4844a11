// flight-can-bench: what one motor command costs on the CAN side, and what the bus carries.
//  - Time per command: flight-motors' encode (calibration, int14 packing, transfer framing)
//    alone, and encode + send on a SocketCAN socket, against a bare write() of a prepared
//    frame on another socket in the same run: the ratio is what the driver adds to the kernel.
//  - Bus load at a command rate with a number of ESCs and their Status rate: frames and bits per
//    second, with the stuff bits of the actual frames counted (bus_load.hpp), as a share of the
//    bit rate.
// Without SocketCAN (this build machine) it prints the encode timing and the load table only.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <CLI/CLI.hpp>
#include <linux/can.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include "flight/can/bus_load.hpp"
#include "flight/can/socketcan_bus.hpp"
#include "motor_driver.hpp"

using namespace flight;
namespace dc = can::dronecan;

namespace {
int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Counts frames and throws them away: the encode cost without a kernel.
class NullPort final : public can::CanPort {
 public:
  bool send(const can::CanFrame& f, std::string*) override { last = f; ++n; return true; }
  int receive(can::CanFrame&, int, std::string*) override { return 0; }
  can::PortCounters counters() const override { can::PortCounters c; c.sent = n; return c; }
  std::string name() const override { return "null"; }
  can::CanFrame last;
  uint64_t n = 0;
};

struct Dist {
  double p50, p99, max;
};
Dist dist(std::vector<int64_t> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return static_cast<double>(v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))]); };
  return {at(0.5), at(0.99), static_cast<double>(v.back())};
}

motors::MotorCommand hover_command(int escs, int k) {
  motors::MotorCommand c;
  c.armed = true;
  c.count = escs;
  for (int i = 0; i < escs; ++i) c.rotor_speed_radps[i] = 429.0 + 20.0 * std::sin(0.01 * k + i);
  return c;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-can-bench: motor command cost and CAN bus load"};
  std::string interface = "vcan0";
  int cycles = 20000, escs = 4;
  double rate_hz = 1000, status_hz = 100, bitrate = 1e6;
  app.add_option("--interface", interface, "SocketCAN interface for the send timing")->capture_default_str();
  app.add_option("--cycles", cycles, "commands timed per case")->capture_default_str();
  app.add_option("--escs", escs, "ESCs on the bus")->capture_default_str();
  app.add_option("--rate", rate_hz, "command rate for the load table, Hz")->capture_default_str();
  app.add_option("--status-rate", status_hz, "each ESC's Status rate for the load table, Hz")->capture_default_str();
  app.add_option("--bitrate", bitrate, "CAN bit rate, bit/s")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  escs = std::clamp(escs, 1, motors::kMaxMotors);

  motors::MotorDriverConfig cfg;
  cfg.esc_count = escs;
  std::printf("%-34s %10s %10s %10s %8s\n", "per command", "p50 (ns)", "p99 (ns)", "max (ns)", "ratio");

  NullPort null_port;
  motors::MotorDriver encode_only(cfg, null_port, now_ns());
  std::vector<int64_t> t(static_cast<size_t>(cycles));
  for (int k = 0; k < cycles; ++k) {
    const auto c = hover_command(escs, k);
    const int64_t a = now_ns();
    encode_only.on_command(c, a);
    t[static_cast<size_t>(k)] = now_ns() - a;
  }
  const Dist enc = dist(t);
  const can::CanFrame sample_command = null_port.last;

  std::string err;
  auto port = can::open_socketcan(interface, err);
  const int raw_fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (!port || raw_fd < 0) {
    std::printf("%-34s %10.0f %10.0f %10.0f %8s\n", "encode (no send)", enc.p50, enc.p99, enc.max, "-");
    std::printf("(no SocketCAN here: %s; the send timing runs in the socketcan-vm guest)\n", err.c_str());
  } else {
    // The baseline: the kernel's cost for one prepared frame on a raw socket, interleaved with
    // the driver's run so that both see the same machine.
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
    ::bind(raw_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    can_frame k{};
    k.can_id = sample_command.id | CAN_EFF_FLAG;
    k.can_dlc = sample_command.len;
    std::memcpy(k.data, sample_command.data.data(), k.can_dlc);
    motors::MotorDriver driver(cfg, *port, now_ns());
    std::vector<int64_t> base(static_cast<size_t>(cycles)), full(static_cast<size_t>(cycles));
    uint64_t base_errors = 0;
    for (int i = 0; i < cycles; ++i) {
      int64_t a = now_ns();
      const bool sent = ::write(raw_fd, &k, sizeof k) == static_cast<ssize_t>(sizeof k);
      base_errors += !sent;
      base[static_cast<size_t>(i)] = now_ns() - a;
      const auto c = hover_command(escs, i);
      a = now_ns();
      driver.on_command(c, a);
      full[static_cast<size_t>(i)] = now_ns() - a;
      if (i % 64 == 0) usleep(200);  // let the interface queue drain, as between real cycles
    }
    const Dist b = dist(base), f = dist(full);
    std::printf("%-34s %10.0f %10.0f %10.0f %8s\n", "bare write() of a prepared frame", b.p50, b.p99, b.max, "1.00");
    std::printf("%-34s %10.0f %10.0f %10.0f %8s\n", "encode (no send)", enc.p50, enc.p99, enc.max, "-");
    std::printf("%-34s %10.0f %10.0f %10.0f %7.2fx\n", "encode + send (flight-motors)", f.p50, f.p99, f.max, f.p50 / b.p50);
    std::printf("p99 ratio %.2fx; send errors: %llu driver, %llu bare, in %d commands each (%s)\n", f.p99 / b.p99,
                static_cast<unsigned long long>(driver.stats().send_errors), static_cast<unsigned long long>(base_errors),
                cycles, interface.c_str());
    ::close(raw_fd);
  }

  // The load table, from frames the driver and an ESC actually produce.
  const int cmd_bits = can::frame_bits_on_wire(sample_command);
  dc::EscStatus s;
  s.voltage_v = 15.9f;
  s.current_a = 4.2f;
  s.temperature_k = 305.0f;
  s.rpm = 4100;
  s.power_rating_pct = 47;
  uint8_t payload[dc::kEscStatus.max_payload];
  const size_t len = dc::encode(s, payload);
  can::CanFrame frames[can::kMaxFramesPerTransfer];
  const size_t nf = can::encode_transfer(16, dc::kEscStatus, 20, 3, payload, len, frames);
  int status_bits = 0;
  for (size_t i = 0; i < nf; ++i) status_bits += can::frame_bits_on_wire(frames[i]);
  dc::NodeStatus ns;
  uint8_t np[dc::kNodeStatus.max_payload];
  can::encode_transfer(24, dc::kNodeStatus, 20, 0, np, dc::encode(ns, np), frames);
  const int node_bits = can::frame_bits_on_wire(frames[0]);

  struct Row { const char* what; double frames_s, bits_s; };
  const double nodes = escs + 1;
  const std::vector<Row> rows = {
      {"RawCommand", rate_hz, rate_hz * cmd_bits},
      {"esc.Status", escs * status_hz * static_cast<double>(nf), escs * status_hz * status_bits},
      {"NodeStatus", nodes, nodes * node_bits},
  };
  std::printf("\nbus load: commands at %.0f Hz, %d ESCs with Status at %.0f Hz each, %.0f kbit/s\n", rate_hz, escs, status_hz,
              bitrate / 1e3);
  std::printf("%-12s %10s %12s %8s   (frame: %d bits/command, %d bits/Status in %zu frames)\n", "type", "frames/s", "bits/s",
              "load", cmd_bits, status_bits, nf);
  double tf = 0, tb = 0;
  for (const auto& r : rows) {
    std::printf("%-12s %10.0f %12.0f %7.2f%%\n", r.what, r.frames_s, r.bits_s, 100 * r.bits_s / bitrate);
    tf += r.frames_s;
    tb += r.bits_s;
  }
  std::printf("%-12s %10.0f %12.0f %7.2f%%\n", "total", tf, tb, 100 * tb / bitrate);
  return 0;
}
