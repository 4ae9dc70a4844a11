#include "control_loop.hpp"

#include <pthread.h>

#include <cerrno>
#include <ctime>
#include <spdlog/spdlog.h>

#include "flight/rt/rt_thread.hpp"
#include "plugin_guard.hpp"
#include "plugin_loader.hpp"

namespace flight::daemon {

namespace {
CoreConfig core_config(const DaemonConfig& c) {
  CoreConfig k;
  k.estimate_timeout_s = c.estimate_timeout_s;
  k.failsafe_descent_s = c.failsafe_descent_s;
  k.period_s = 1.0 / c.loop_rate_hz;
  k.mocap_timeout_s = c.mocap_timeout_s;
  k.mocap_hold_s = c.mocap_hold_s;
  k.setpoint_timeout_s = c.setpoint_timeout_s;
  k.setpoint_land_after_s = c.setpoint_land_after_s;
  k.setpoint_loss = c.setpoint_loss;
  k.follow_after_mission = c.follow_after_mission;
  k.envelope = c.envelope;
  k.watchdog = c.watchdog;
  k.watchdog_on = c.time_mode == TimeMode::realtime;
  return k;
}

bool timed_wait(sem_t* s, int64_t timeout_ns) {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const int64_t t = static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec + timeout_ns;
  ts.tv_sec = t / 1'000'000'000;
  ts.tv_nsec = t % 1'000'000'000;
  while (sem_timedwait(s, &ts) != 0) {
    if (errno != EINTR) return false;
  }
  return true;
}
}  // namespace

ControlLoop::ControlLoop(const DaemonConfig& cfg, const model::VehicleModel& vehicle,
                         std::unique_ptr<LoadedPlugin> plugin, Sink sink, StatusSink status)
    : cfg_(cfg),
      plugin_(std::move(plugin)),
      core_(vehicle, core_config(cfg)),
      sink_(std::move(sink)),
      status_sink_(std::move(status)),
      period_ns_(static_cast<int64_t>(1e9 / cfg.loop_rate_hz)) {
  sem_init(&estimate_ready_, 0, 0);
  sem_init(&outbox_ready_, 0, 0);
  sem_init(&result_ready_, 0, 0);
  core_.set_plugin(plugin_.get());
  core_.set_step_clock(&rt::monotonic_ns);
  // A status asked for before the first cycle names the controller too.
  stats_.active = latest_snapshot_.active = plugin_.get();
}

ControlLoop::~ControlLoop() {
  stop();
  sem_destroy(&estimate_ready_);
  sem_destroy(&outbox_ready_);
  sem_destroy(&result_ready_);
}

void ControlLoop::on_ground_setpoint(const GroundSetpoint& g, bool valid) {
  // Every sample goes to the core, which judges stamps (and counts the bad ones): a filter here
  // that trusted a stamp could be shut by one sample stamped far in the future. A late sample
  // overwriting a newer one not yet read costs one sample; the core ignores it as old.
  if (valid) latest_ground_.write(g);
  if (cfg_.time_mode == TimeMode::lockstep) {
    uint64_t cur = ground_step_.load();
    while (g.step + 1 > cur && !ground_step_.compare_exchange_weak(cur, g.step + 1)) {
    }
    ground_waiting_.store(true);
  }
}

void ControlLoop::wait_for_ground_step(uint64_t step) {
  if (!ground_waiting_.load()) return;
  // The station answers each step right after the simulator publishes it; a station that stays
  // silent this long has stopped, and the loop goes on without it until it is heard again.
  const int64_t give_up = rt::monotonic_ns() + 1'000'000'000;
  while (ground_step_.load() < step + 1) {
    if (stop_.load() || rt::monotonic_ns() > give_up) {
      ground_waiting_.store(false);
      return;
    }
    std::this_thread::yield();
  }
}

void ControlLoop::on_estimate(const Estimate& e) {
  if (cfg_.time_mode == TimeMode::lockstep) {
    if (newest_queued_step_ != kNoStep && e.step <= newest_queued_step_) {
      repeated_estimates_.fetch_add(1, std::memory_order_relaxed);
      if (e.step == newest_queued_step_) {
        resend_step_.store(e.step);
        sem_post(&outbox_ready_);
      }
      return;  // an older step: its answer is long consumed
    }
    newest_queued_step_ = e.step;
    while (!lockstep_estimates_.try_push(e) && !stop_.load()) std::this_thread::yield();
    sem_post(&estimate_ready_);
  } else if (cfg_.trigger == LoopTrigger::estimate) {
    // Stamped here, not at reception: the wake-up latency starts at the hand-over, and what the
    // listener took before it is transport (mocap_transport).
    Estimate posted = e;
    posted.posted_ns = rt::monotonic_ns();
    latest_estimate_.write(posted);
    sem_post(&estimate_ready_);
  } else {
    latest_estimate_.write(e);
  }
}

uint32_t ControlLoop::push_command(CommandEvent ev) {
  if (++next_command_id_ == 0) ++next_command_id_;  // 0 means "not queued"
  ev.id = next_command_id_;
  return commands_.try_push(ev) ? ev.id : 0;
}

bool ControlLoop::await_result(uint32_t id, std::chrono::milliseconds timeout, CommandResult& out) {
  const int64_t deadline = rt::monotonic_ns() + static_cast<int64_t>(timeout.count()) * 1'000'000;
  while (true) {
    while (results_.try_pop(out))
      if (out.id == id) return true;
    const int64_t left = deadline - rt::monotonic_ns();
    if (left <= 0) return false;
    (void)timed_wait(&result_ready_, left);
  }
}

bool ControlLoop::offer_swap(const SwapOffer& offer) {
  std::lock_guard<std::mutex> l(offer_mutex_);
  return offers_.try_push(offer);
}

// Set once by the RT thread before its loop starts (the mutex is never taken inside the loop).
void ControlLoop::set_rt_message(const std::string& m) {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  rt_message_ = m;
}

std::string ControlLoop::rt_message() {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return rt_message_;
}

LoopSnapshot ControlLoop::snapshot() {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return latest_snapshot_;
}

void ControlLoop::start() {
  stop_ = false;
  publisher_stop_ = false;
  running_ = true;
  publisher_thread_ = std::thread([this] { publisher_main(); });
  rt_thread_ = std::thread([this] { rt_main(); });
}

void ControlLoop::stop() {
  stop_ = true;
  sem_post(&estimate_ready_);
  if (rt_thread_.joinable()) rt_thread_.join();
  // The RT thread has stopped: let the publisher drain what it sent, then end.
  publisher_stop_ = true;
  sem_post(&outbox_ready_);
  if (publisher_thread_.joinable()) publisher_thread_.join();
  running_ = false;
}

void ControlLoop::rt_main() {
  // Named for `ps -L`, `top -H` and the tests that check which thread runs where.
  pthread_setname_np(pthread_self(), "flightd-control");
  PluginGuard::prepare_thread();  // before mlockall, so its stack is locked with the rest
  if (cfg_.time_mode == TimeMode::realtime) {
    // This thread runs above every other (which run at rt.dds_priority in real time, or SCHED_OTHER).
    std::string msg;
    if (cfg_.lock_memory) {
      const auto m = rt::lock_memory();
      msg += m.message + "; ";
      if (m.ok) rt::prefault_heap();
    }
    const auto a = rt::set_thread_affinity(cfg_.rt_cpu);
    const auto f = rt::configure_sched_fifo(cfg_.rt_priority);
    rt::prefault_stack();
    msg += f.message;
    if (!a.ok) msg += "; " + a.message;
    if (cfg_.trigger == LoopTrigger::estimate) msg += "; cycles triggered by estimates";
    set_rt_message(msg);
    if (f.ok) spdlog::info("control thread: {}", msg);
    else spdlog::warn("control thread: {}", msg);
    if (cfg_.trigger == LoopTrigger::estimate) run_on_estimates();
    else run_realtime();
  } else {
    set_rt_message("lockstep: driven by the simulator's steps");
    run_lockstep();
  }
}

void ControlLoop::cycle(int64_t now_ns, const Estimate* fresh) {
  const int64_t t0 = rt::monotonic_ns();
  CommandEvent ev;
  while (commands_.try_pop(ev)) {
    CommandResult r;
    if (ev.kind == CommandEvent::reset_stats) {
      reset_stats();
      r.id = ev.id;
      r.ok = true;
      r.code = CommandCode::done;
    } else {
      core_.apply(ev, now_ns);
      r = core_.last_result();
    }
    // The requester drains the queue as it waits; one that gave up leaves it to the next wait.
    if (results_.try_push(r)) sem_post(&result_ready_);
  }

  SwapOffer offer;
  auto& sw = core_.controller_switch();
  while (offers_.try_pop(offer)) {
    if (offer.mission_item >= 0) {
      if (!core_.prepare_mission_swap(static_cast<size_t>(offer.mission_item), offer.plugin, offer.policy))
        (void)released_.try_push(offer.plugin);
    } else {
      sw.offer(offer.plugin, offer.policy, offer.id);
    }
  }
  sw.set_missed_total(stats_.overruns);

  PublishItem item;
  GroundSetpoint g;
  const bool have_ground = latest_ground_.read(g);
  item.out = core_.cycle(now_ns, fresh, have_ground ? &g : nullptr);
  const uint64_t newest_event = core_.last_event().seq;
  for (uint64_t q = queued_event_seq_ + 1; q <= newest_event; ++q)
    if (newest_event - q < FlightCore::kRecentEvents) (void)events_.try_push(TimedEvent{now_ns, core_.recent_event(q)});
  queued_event_seq_ = newest_event;
  if (core_.stepped()) (void)samples_.try_push(VetSample{core_.last_input(), core_.last_output()});
  item.stamp_ns = now_ns;
  const Estimate& used = core_.estimate();
  item.sample_stamp_ns = used.stamp_ns;
  item.step = fresh ? fresh->step : used.step;
  if (cfg_.time_mode == TimeMode::lockstep) {
    // Every step must be answered, or the simulator waits forever: wait for room.
    while (!outbox_.try_push(item) && !stop_.load()) std::this_thread::yield();
  } else if (!outbox_.try_push(item)) {
    dropped_outputs_.fetch_add(1, std::memory_order_relaxed);
  }
  sem_post(&outbox_ready_);

  if (fresh) stats_.input_age.record(now_ns - fresh->stamp_ns);
  // Cycle time is wake-up to output handed over: what the actuators wait for.
  const int64_t t1 = rt::monotonic_ns();
  stats_.cycle_time.record(t1 - t0);
  // A candidate's shadow step runs now, in the slack before the next deadline; were it to
  // overrun, the deadline count would show it.
  if (!core_.plugins_dead() && !PluginGuard::run([&] { sw.shadow_step(); }))
    core_.plugin_crashed(now_ns, "a swap candidate's shadow step()", PluginGuard::last_cause());
  const LoadedPlugin* gone = nullptr;
  while (sw.pop_released(gone)) {
    // The manager drains this every few ms; should it ever be full, keep the instance alive
    // (a leak) rather than let anyone destroy what might still be referenced.
    (void)released_.try_push(gone);
  }
  SwapReport rep;
  bool swap_event = false;
  while (sw.pop_report(rep)) {
    (void)swap_reports_.try_push(rep);
    stats_.last_swap = rep;
    swap_event = true;
  }
  stats_.active = sw.active();
  stats_.previous = sw.previous();
  stats_.candidate = sw.candidate();
  if (fresh && cfg_.time_mode == TimeMode::realtime && fresh->mocap_sample_stamp_ns > last_mocap_stamp_ns_) {
    // The first command computed from a new mocap sample: the sensor-to-actuator latency.
    last_mocap_stamp_ns_ = fresh->mocap_sample_stamp_ns;
    stats_.sensor_to_actuator.record(t1 - fresh->mocap_sample_stamp_ns);
    stats_.mocap_transport.record(fresh->received_ns - fresh->mocap_sample_stamp_ns);
  }
  stats_.stamp_ns = now_ns;
  stats_.step = item.step;
  stats_.mode = core_.mode();
  stats_.mission_complete = core_.mission_complete();
  stats_.origin_m = core_.origin();
  stats_.phase = item.out.reference.phase;
  stats_.core = core_.counters();
  stats_.event = core_.last_event();
  // A 2 kB copy every few cycles is cheap; every cycle would be wasteful. Mode changes and
  // events go out at once.
  if ((stats_.core.cycles & 7) == 0 || swap_event || stats_.event.seq != published_event_seq_ ||
      stats_.mode != published_mode_) {
    snapshots_.write(stats_);
    published_event_seq_ = stats_.event.seq;
    published_mode_ = stats_.mode;
  }
}

void ControlLoop::reset_stats() {
  stats_.wake_latency.reset();
  stats_.cycle_time.reset();
  stats_.input_age.reset();
  stats_.sensor_to_actuator.reset();
  stats_.mocap_transport.reset();
  stats_.overruns = 0;
  stats_.trigger_timeouts = 0;
}

void ControlLoop::run_realtime() {
  int64_t next = rt::monotonic_ns() + period_ns_;
  while (!stop_.load(std::memory_order_relaxed)) {
    rt::sleep_until_ns(next);
    const int64_t woke = rt::monotonic_ns();
    stats_.wake_latency.record(woke - next);
    Estimate e;
    const bool fresh = latest_estimate_.read(e);
    cycle(woke, fresh ? &e : nullptr);
    next += period_ns_;
    const int64_t after = rt::monotonic_ns();
    // Late cycles in a row, each once however many deadlines it skipped: one long stall of the
    // host is one late cycle, a controller that is always too slow is many.
    late_in_a_row_ = after > next ? late_in_a_row_ + 1 : 0;
    core_.set_overruns_in_a_row(late_in_a_row_);
    if (after > next) {
      // Missed: count every deadline we slept past, and restart from now rather than run a burst
      // of late cycles back to back.
      stats_.overruns += static_cast<uint64_t>((after - next) / period_ns_ + 1);
      next += ((after - next) / period_ns_ + 1) * period_ns_;
    }
  }
}

void ControlLoop::wait_estimate_until(int64_t deadline_ns) {
  const timespec ts{static_cast<time_t>(deadline_ns / 1'000'000'000), static_cast<long>(deadline_ns % 1'000'000'000)};
  if (sem_clockwait(&estimate_ready_, CLOCK_MONOTONIC, &ts) != 0) return;  // the deadline (or a signal)
  // One look at the buffer serves every post made so far: drop the rest of the count, so that the
  // next wait sleeps instead of returning at once for estimates already read.
  while (sem_trywait(&estimate_ready_) == 0) {
  }
}

void ControlLoop::run_on_estimates() {
  EstimateTrigger trigger(period_ns_);
  trigger.start(rt::monotonic_ns());
  Estimate held;  // the newest estimate read, kept until a cycle runs on it
  bool have_fresh = false, stream_started = false;
  while (!stop_.load(std::memory_order_relaxed)) {
    Estimate e;
    if (latest_estimate_.read(e)) {
      held = e;
      have_fresh = stream_started = true;
      trigger.on_estimate(e.posted_ns, e.mocap_sample_stamp_ns);
    }
    const EstimateTrigger::Due due = trigger.next();
    if (rt::monotonic_ns() < due.at_ns) {
      wait_estimate_until(due.at_ns);
      continue;  // an estimate posted meanwhile may make a cycle due sooner
    }
    const int64_t woke = rt::monotonic_ns();
    stats_.wake_latency.record(woke - due.at_ns);
    // Before the first estimate nothing is late: the stream has not started (flightd up before
    // the estimator). From then on each timeout is an estimate that did not come in time.
    if (due.reason == EstimateTrigger::Reason::timeout && stream_started) ++stats_.trigger_timeouts;
    cycle(woke, have_fresh ? &held : nullptr);
    have_fresh = false;
    trigger.ran(due, woke);
    // The command is late once the next cycle would have been due: a period after this one was.
    const int64_t late = rt::monotonic_ns() - (due.at_ns + period_ns_);
    if (late > 0) stats_.overruns += static_cast<uint64_t>(late / period_ns_ + 1);
    late_in_a_row_ = late > 0 ? late_in_a_row_ + 1 : 0;
    core_.set_overruns_in_a_row(late_in_a_row_);
  }
}

void ControlLoop::run_lockstep() {
  while (!stop_.load(std::memory_order_relaxed)) {
    if (!timed_wait(&estimate_ready_, 200'000'000)) continue;
    Estimate e;
    while (lockstep_estimates_.try_pop(e)) {
      wait_for_ground_step(e.step);
      cycle(e.stamp_ns, &e);
    }
  }
}

void ControlLoop::publisher_main() {
  pthread_setname_np(pthread_self(), "flightd-publish");
  if (cfg_.time_mode == TimeMode::realtime && cfg_.rt_cpu >= 0) {
    // On the control thread's CPU, below it (at rt.dds_priority). The control thread wakes this one at the end of
    // every cycle (sem_post), and waking a thread on another CPU takes an inter-processor
    // interrupt inside the cycle: on a 2-vCPU VM 16-32 us of the ~25 us cycle, against 4-8 us for
    // a wake-up on the same CPU. Here it runs in the slack after the cycle, when the control
    // thread sleeps, and the control thread preempts it whenever it has to run.
    const auto a = rt::set_thread_affinity(cfg_.rt_cpu);
    if (a.ok) spdlog::info("publisher thread: on CPU {} beside the control thread, below it", cfg_.rt_cpu);
    else spdlog::warn("publisher thread: {}", a.message);
  }
  const auto status_period_ns = static_cast<int64_t>(1e9 / cfg_.status_rate_hz);
  int64_t next_status = rt::monotonic_ns();
  PublishItem item;
  bool sent_any = false;
  while (true) {
    timed_wait(&outbox_ready_, 20'000'000);
    while (outbox_.try_pop(item)) {
      sink_(item);
      sent_any = true;
    }
    TimedEvent te;
    while (events_.try_pop(te))
      if (event_sink_) event_sink_(te.stamp_ns, te.event);
    // The step asked for again is the newest one, so it is either the item just sent or still
    // being computed (then it goes out normally and the request is moot).
    const uint64_t again = resend_step_.exchange(kNoStep);
    if (again != kNoStep && sent_any && item.step == again) {
      sink_(item);
      resent_commands_.fetch_add(1, std::memory_order_relaxed);
      spdlog::warn("lockstep: the simulator asked for step {} again; its command is re-sent", again);
    }
    // The publisher is the snapshot buffer's one reader; others get a copy under a plain mutex,
    // which the RT thread never touches.
    LoopSnapshot s;
    bool swap_changed = false;
    if (snapshots_.read(s)) {
      std::lock_guard<std::mutex> lock(snapshot_mutex_);
      latest_snapshot_ = s;
      // A swap's settling goes out at once, not at the next status period: in lockstep at 20x
      // real time a swap began and settled between two 10 Hz statuses, and the one that said it
      // settled was never sent (8 of 24 in one run of SwapFlight).
      swap_changed = s.last_swap.seq != status_swap_seq_ || s.last_swap.final != status_swap_final_;
    }
    const int64_t now = rt::monotonic_ns();
    if (now >= next_status || swap_changed) {
      if (now >= next_status) next_status = now + status_period_ns;
      const LoopSnapshot out = snapshot();
      status_swap_seq_ = out.last_swap.seq;
      status_swap_final_ = out.last_swap.final;
      status_sink_(out);
    }
    if (publisher_stop_.load()) break;
  }
  while (outbox_.try_pop(item)) sink_(item);
}

}  // namespace flight::daemon
