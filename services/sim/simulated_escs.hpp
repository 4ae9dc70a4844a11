// DroneCAN ESC nodes for flight-sim: with them the simulated plant sits on a CAN bus exactly
// where a vehicle's ESCs sit. They take RawCommand from any node, turn each ESC's value into a
// rotor speed command through the same calibration flight-motors uses, answer with Status at a
// configured rate and NodeStatus at 1 Hz, each ESC from its own node ID. Like a real ESC they
// stop their motor when commands stop coming.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "flight/can/bus.hpp"
#include "flight/can/esc_calibration.hpp"
#include "flight/can/transfer.hpp"

namespace flight::sim {

inline constexpr int kMaxEscs = 8;

// Node IDs first .. first + count - 1, the convention flight-sim uses without --esc-node-ids.
std::vector<uint8_t> consecutive_node_ids(int count, uint8_t first = 20);

struct SimulatedEscConfig {
  std::vector<uint8_t> node_ids = consecutive_node_ids(4);  // ESC i answers from node_ids[i]
  double status_rate_hz = 100.0;
  double command_timeout_s = 0.2;
  double supply_voltage_v = 16.0;
  double k_drag = 9.39741e-7;   // N m s^2/rad^2: shaft torque k_d w^2 gives the electrical current
  double efficiency = 0.8;
  can::EscCalibration calibration = can::EscCalibration::linear(900.0);
};

// A RawCommand as the ESCs took it: who sent it, its transfer ID, and each ESC's raw value.
struct RawCommandTransfer {
  uint8_t source = 0;
  uint8_t transfer_id = 0;
  std::array<int, kMaxEscs> raw{};
};

struct SimulatedEscStats {
  uint64_t raw_commands = 0, status_sent = 0, node_status_sent = 0, send_errors = 0;
};

class SimulatedEscs {
 public:
  SimulatedEscs(SimulatedEscConfig cfg, can::CanPort& port, int64_t start_ns);

  // True when f completed a RawCommand; *taken (if given) then describes it.
  bool on_frame(const can::CanFrame& f, int64_t now_ns, RawCommandTransfer* taken = nullptr);
  // What ESC i makes of raw value r: the rotor speed command (the calibration inverted).
  double to_speed(int raw) const { return cfg_.calibration.to_speed(raw); }
  const can::EscCalibration& calibration() const { return cfg_.calibration; }
  // The rotor speed command of each ESC now (0 after the command timeout).
  std::array<double, kMaxEscs> commanded(int64_t now_ns) const;
  bool armed(int64_t now_ns) const;
  // Sends what is due: Status with the measured rotor speeds, NodeStatus.
  void tick(int64_t now_ns, const std::array<double, kMaxEscs>& rotor_speed_radps);

  int count() const { return static_cast<int>(cfg_.node_ids.size()); }
  const SimulatedEscStats& stats() const { return stats_; }
  const can::ReassemblyCounters& reassembly() const { return rx_.counters(); }

 private:
  void send(const can::dronecan::DataType& type, uint8_t priority, uint8_t node, can::TransferIdCounter& tid,
            const uint8_t* payload, size_t len);

  SimulatedEscConfig cfg_;
  can::CanPort& port_;
  can::Reassembler rx_;
  std::array<int, kMaxEscs> raw_{};
  int64_t last_command_ns_ = -1;
  int64_t start_ns_, next_status_ns_ = 0, next_node_status_ns_ = 0;
  std::array<can::TransferIdCounter, kMaxEscs> status_tid_{}, node_tid_{};
  SimulatedEscStats stats_;
};

}  // namespace flight::sim
