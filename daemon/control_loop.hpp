#pragma once
// The RT thread of flightd and the two threads that serve it.
//
//   DDS listener  --Estimate (triple buffer / lockstep queue)-->  RT thread  --CycleOutput (SPSC)-->  publisher
//   DDS listener  --GroundSetpoint (triple buffer)------------->  RT thread  --EventText (SPSC)---->  publisher (log)
//   service       --CommandEvent (SPSC)------------------------>  RT thread  --LoopSnapshot (triple buffer)--> status
//
// Real-time mode: the RT thread runs SCHED_FIFO (when permitted), sleeps to absolute deadlines on
// CLOCK_MONOTONIC, reads the newest estimate without blocking and counts every missed deadline.
// With `trigger: estimate` it sleeps on a POSIX semaphore instead, which the DDS listener posts
// after each estimate (sem_post is a futex wake: no allocation, no mutex, async-signal-safe; the
// RT thread waits with sem_clockwait on CLOCK_MONOTONIC, so the same clock gives its timeout),
// and runs a cycle when EstimateTrigger (loop_trigger.hpp) says one is due. Its wake-up latency
// is measured from the instant the cycle became due (the estimate's hand-over, or the grid slot or
// timeout it waited for) to the thread running; a cycle that ends more than a period after it
// became due is a missed deadline. Timer mode measures from the timer's deadline, as before.
// Lockstep mode: the simulator owns time; the RT thread runs one cycle per estimate, in order,
// stamped with the estimate's (simulated) time. The cycle itself is the same code in both modes.
// A step's estimate that arrives again means the simulator did not get our answer (Fast DDS can
// lose a transient-local sample around discovery): the publisher re-sends that step's command,
// and no second cycle runs.
// Lockstep with a ground station: once its stream has been seen, the cycle of step k waits
// (bounded, in wall time) until the station has answered step k too, so that which setpoint a
// cycle sees does not depend on thread scheduling.
// Nothing on the RT side locks or allocates; DDS writes happen on the publisher thread.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <semaphore.h>
#include <thread>

#include "config.hpp"
#include "flight/rt/histogram.hpp"
#include "flight/rt/spsc_queue.hpp"
#include "flight/rt/triple_buffer.hpp"
#include "flight_core.hpp"
#include "loop_trigger.hpp"
#include "plugin_vetting.hpp"

namespace flight::daemon {

struct LoopSnapshot {
  int64_t stamp_ns = 0;
  uint64_t step = 0;
  uint64_t overruns = 0;
  uint64_t trigger_timeouts = 0;  // trigger: estimate: cycles run because no estimate came in time
  Mode mode = Mode::disarmed;
  bool mission_complete = false;
  std::array<double, 3> origin_m{};  // where the vehicle was armed (FlightCore::origin)
  int phase = -1;
  CoreCounters core;
  EventText event;
  rt::LatencyHistogram wake_latency, cycle_time, input_age;
  // Real time only (lockstep stamps are simulated time): from the instant the camera saw the
  // vehicle to the command computed from it, and the part of that spent reaching flightd.
  rt::LatencyHistogram sensor_to_actuator, mocap_transport;
  // Controllers: compared by address only (the manager owns them and knows their names).
  const LoadedPlugin* active = nullptr;
  const LoadedPlugin* previous = nullptr;
  const LoadedPlugin* candidate = nullptr;
  SwapReport last_swap;  // seq 0: none yet
};

// A swap handed from the manager to the RT thread.
struct SwapOffer {
  const LoadedPlugin* plugin = nullptr;
  SwapPolicy policy;
  uint32_t id = 0;
  int mission_item = -1;  // >= 0: prepared for that mission item's `swap:` instead of now
};

// A cycle's result on its way to the publisher thread.
struct PublishItem {
  int64_t stamp_ns = 0;
  int64_t sample_stamp_ns = 0;
  uint64_t step = 0;
  CycleOutput out;
};

class ControlLoop {
 public:
  using Sink = std::function<void(const PublishItem&)>;       // [publisher thread]
  using StatusSink = std::function<void(const LoopSnapshot&)>; // [publisher thread]

  ControlLoop(const DaemonConfig& cfg, const model::VehicleModel& vehicle, std::unique_ptr<LoadedPlugin> plugin,
              Sink sink, StatusSink status);
  ~ControlLoop();

  void on_estimate(const Estimate& e);        // [DDS listener thread]
  // A ground-station message; valid false: the station's lockstep tick (nothing delivered).
  void on_ground_setpoint(const GroundSetpoint& g, bool valid);  // [DDS listener thread]
  // Queues a request for the next cycle and returns its id (0: the queue is full). [service thread]
  uint32_t push_command(CommandEvent ev);
  // Waits for request `id`'s result, at most `timeout` (false: none came; a cycle runs only when
  // an estimate or the timer says so). Results of other ids are dropped. [service thread]
  bool await_result(uint32_t id, std::chrono::milliseconds timeout, CommandResult& out);
  // Hot-swap plumbing for the plugin manager. [non-rt threads; offer is serialised internally]
  bool offer_swap(const SwapOffer& offer);
  bool pop_released(const LoadedPlugin*& p) { return released_.try_pop(p); }
  bool pop_swap_report(SwapReport& r) { return swap_reports_.try_pop(r); }
  bool pop_sample(VetSample& s) { return samples_.try_pop(s); }
  // The controller the loop was built with, for the manager to own from now on.
  std::unique_ptr<LoadedPlugin> release_initial_plugin() { return std::move(plugin_); }
  // What the RT thread last reported. [any non-RT thread]
  LoopSnapshot snapshot();

  // Before start(): arm and fly this mission at the first valid estimate.
  void set_autostart(const mission::Mission* m) { core_.set_autostart(m); }
  void set_autostart(const mission::AttitudeSteps* s) { core_.set_autostart(s); }
  void set_arm_not_before(int64_t ns) { core_.set_arm_not_before(ns); }
  void set_resume(const std::array<double, 3>& origin_m) { core_.set_resume(origin_m); }
  void start();
  void stop();
  // What the RT thread got of its real-time setup (SCHED_FIFO, mlockall, affinity).
  std::string rt_message();
  using EventSink = std::function<void(int64_t stamp_ns, const EventText&)>;  // [publisher thread]
  // Every event of the core, each once, in order (the status carries only the newest).
  void set_event_sink(EventSink s) { event_sink_ = std::move(s); }
  [[nodiscard]] bool running() const { return running_.load(); }
  [[nodiscard]] uint64_t dropped_outputs() const { return dropped_outputs_.load(); }
  // Lockstep: estimates that repeated a step already run, and commands re-sent for them.
  [[nodiscard]] uint64_t repeated_estimates() const { return repeated_estimates_.load(); }
  [[nodiscard]] uint64_t resent_commands() const { return resent_commands_.load(); }

 private:
  void rt_main();
  void run_realtime();
  void run_on_estimates();
  // Sleeps until an estimate is posted or deadline_ns (CLOCK_MONOTONIC) passes.
  void wait_estimate_until(int64_t deadline_ns);
  void run_lockstep();
  void cycle(int64_t now_ns, const Estimate* fresh);
  void wait_for_ground_step(uint64_t step);
  void reset_stats();
  void publisher_main();
  void set_rt_message(const std::string& m);

  DaemonConfig cfg_;
  std::unique_ptr<LoadedPlugin> plugin_;
  FlightCore core_;
  Sink sink_;
  StatusSink status_sink_;
  int64_t period_ns_;

  rt::TripleBuffer<Estimate> latest_estimate_;
  rt::TripleBuffer<GroundSetpoint> latest_ground_;
  std::atomic<uint64_t> ground_step_{0};        // newest lockstep step the station answered, +1
  std::atomic<bool> ground_waiting_{false};     // lockstep: wait for the station's step
  struct TimedEvent {
    int64_t stamp_ns = 0;
    EventText event;
  };
  rt::SpscQueue<TimedEvent, 256> events_;
  uint64_t queued_event_seq_ = 0;               // RT thread
  EventSink event_sink_;
  rt::SpscQueue<Estimate, 4096> lockstep_estimates_;
  sem_t estimate_ready_{};  // lockstep: a step is queued; trigger: estimate: a new one is there
  rt::SpscQueue<CommandEvent, 64> commands_;
  uint32_t next_command_id_ = 0;               // service thread
  rt::SpscQueue<CommandResult, 64> results_;   // RT thread -> service thread, one per command
  sem_t result_ready_{};
  rt::SpscQueue<PublishItem, 1024> outbox_;
  std::mutex offer_mutex_;  // producers' side only: the RT thread pops without it
  // A mission's swaps are all offered before the loop starts: room for as many as FlightCore
  // prepares (kMaxMissionSwaps), not only for flightctl's one at a time.
  rt::SpscQueue<SwapOffer, 64> offers_;
  rt::SpscQueue<const LoadedPlugin*, 64> released_;
  rt::SpscQueue<SwapReport, 64> swap_reports_;
  rt::SpscQueue<VetSample, 512> samples_;
  sem_t outbox_ready_{};
  rt::TripleBuffer<LoopSnapshot> snapshots_;
  LoopSnapshot stats_;  // RT thread's own
  std::mutex snapshot_mutex_;  // guards latest_snapshot_ and rt_message_; never taken in the loop
  LoopSnapshot latest_snapshot_;

  int64_t last_mocap_stamp_ns_ = 0;  // RT thread: count each mocap sample once
  int late_in_a_row_ = 0;            // RT thread: cycles that ended past their deadline, in a row
  uint64_t published_event_seq_ = 0;
  // The publisher thread's: the swap report the last status carried.
  uint64_t status_swap_seq_ = 0;
  bool status_swap_final_ = false;
  Mode published_mode_ = Mode::disarmed;

  std::atomic<bool> stop_{false};
  std::atomic<bool> publisher_stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<uint64_t> dropped_outputs_{0};
  // Lockstep duplicates: the listener's view of the newest step queued, and the step whose
  // command the publisher should send again (kNoStep when none).
  static constexpr uint64_t kNoStep = ~uint64_t{0};
  uint64_t newest_queued_step_ = kNoStep;  // DDS listener thread only
  std::atomic<uint64_t> resend_step_{kNoStep};
  std::atomic<uint64_t> repeated_estimates_{0}, resent_commands_{0};
  std::thread rt_thread_, publisher_thread_;
  std::string rt_message_;
};

}  // namespace flight::daemon
