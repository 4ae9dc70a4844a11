#include "plugin_manager.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <spdlog/spdlog.h>

namespace flight::daemon {

namespace {
constexpr size_t kRecentSamples = 300;

nlohmann::json record_json(const SwapRecord& rec) {
  if (!rec.reached_loop)
    return {{"to", rec.requested}, {"result", "refused: " + rec.refusal}, {"output_step", 0.0}, {"deviation_m", 0.0},
            {"missed_cycles", 0}};
  const SwapReport& r = rec.report;
  return {{"id", r.id},
          {"final", r.final},
          {"from", r.from},
          {"to", r.to},
          {"result", swap_result_text(r)},
          {"output_step", r.output_step},
          {"deviation_m", r.deviation_m},
          {"missed_cycles", r.missed_cycles},
          {"shadow_step_max_us", r.shadow_step_max_us},
          {"switch_time_s", static_cast<double>(r.switch_ns) * 1e-9}};
}
}  // namespace

std::string swap_result_text(const SwapReport& r) {
  std::string result = swap_result_name(r.result);
  if (r.result != SwapResult::switched || r.reason[0]) result += std::string(": ") + r.reason;
  return result;
}

PluginManager::PluginManager(const ManagerConfig& cfg, const model::VehicleModel& vehicle, ControlLoop& loop)
    : cfg_(cfg), vehicle_(vehicle), loop_(loop) {}

PluginManager::~PluginManager() { stop(); }

void PluginManager::start() {
  if (auto initial = loop_.release_initial_plugin()) {
    const LoadedPlugin* raw = initial.get();
    owned_[raw] = std::move(initial);
  }
  thread_ = std::thread([this] { run(); });
}

void PluginManager::stop() {
  {
    std::lock_guard<std::mutex> l(m_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void PluginManager::request_swap(const std::string& name_or_path, const std::string& params_yaml, Done done) {
  {
    std::lock_guard<std::mutex> l(m_);
    jobs_.push_back({name_or_path, params_yaml, std::move(done)});
  }
  cv_.notify_all();
}

std::unique_ptr<LoadedPlugin> PluginManager::vet_and_load(const std::string& name_or_path,
                                                          const std::string& params_yaml, std::string& why) {
  const std::string path = resolve_plugin_path(name_or_path, cfg_.plugin_dir);
  const PluginPolicy policy{cfg_.plugin_dir, cfg_.require_root_owned};
  if (auto err = check_plugin_file(path, policy); !err.empty()) {
    why = err;
    return nullptr;
  }
  VetRequest req;
  req.program = cfg_.vet_program;
  req.plugin_path = path;
  req.model_path = cfg_.model_path;
  req.params_yaml = params_yaml;
  req.period_s = cfg_.period_s;
  req.step_budget_s = cfg_.policy.step_budget_s;
  req.max_thrust_n = cfg_.policy.max_thrust_n;
  req.timeout_s = cfg_.vet_timeout_s;
  {
    std::lock_guard<std::mutex> l(m_);
    req.samples.assign(recent_.begin(), recent_.end());
  }
  const VetResult v = vet_in_child(req);
  if (!v.ok) {
    why = v.reason;
    return nullptr;
  }
  spdlog::info("vetted {}: {} step() calls, {:.1f} us p99, {:.1f} us max", path, v.steps, v.step_p99_us, v.step_max_us);
  auto p = load_plugin(path, policy, to_abi(vehicle_), params_yaml, cfg_.period_s, why);
  // Multirotors swap between thrust-torque controllers, the 2-DOF helicopter between motor-voltage
  // ones (load_plugin has already refused a controller for the other kind of vehicle).
  const int32_t swappable = vehicle_.kind == model::VehicleKind::heli2dof ? FLIGHT_OUTPUT_MOTOR_VOLTAGE : FLIGHT_OUTPUT_THRUST_TORQUE;
  if (p && p->entry().output_kind != swappable) {
    why = "plugin '" + path + "' does not output " + (swappable == FLIGHT_OUTPUT_MOTOR_VOLTAGE ? "motor voltages" : "thrust and torques") +
          ", which flightd swaps between on this vehicle";
    return nullptr;
  }
  return p;
}

SwapOutcome PluginManager::do_swap(const Job& job) {
  SwapOutcome o;
  std::string why;
  auto p = vet_and_load(job.plugin, job.params, why);
  if (!p) {
    o.message = "refused: " + why;
    spdlog::warn("swap to '{}' {}", job.plugin, o.message);
    std::lock_guard<std::mutex> l(m_);
    history_.push_back({false, job.plugin, why, {}});
    return o;
  }
  // One swap at a time: the previous one's window must have closed (it may still roll back).
  const auto settle_by = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < settle_by) {
    drain_loop();
    bool open = false;
    {
      std::lock_guard<std::mutex> l(m_);
      for (const auto& h : history_) open = open || (h.reached_loop && !h.report.final);
    }
    if (!open) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const LoadedPlugin* raw = p.get();
  uint32_t id = 0;
  {
    std::lock_guard<std::mutex> l(m_);
    owned_[raw] = std::move(p);
    id = next_id_++;
  }
  if (!loop_.offer_swap({raw, cfg_.policy, id, -1})) {
    std::lock_guard<std::mutex> l(m_);
    owned_.erase(raw);
    o.message = "refused: the loop's swap queue is full";
    return o;
  }
  // The shadow run takes policy.shadow_cycles of the loop; in lockstep that is simulated time,
  // so wait generously in wall time.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    drain_loop();
    {
      std::lock_guard<std::mutex> l(m_);
      for (const auto& h : history_) {
        if (h.reached_loop && h.report.id == id) {
          o.ok = h.report.result == SwapResult::switched;
          o.message = swap_result_text(h.report);
          o.report = h.report;
          return o;
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  o.message = "no answer from the control loop within 60 s (is it running?)";
  return o;
}

void PluginManager::drain_loop() {
  const LoadedPlugin* gone = nullptr;
  SwapReport r;
  VetSample s;
  std::lock_guard<std::mutex> l(m_);
  while (loop_.pop_sample(s)) {
    recent_.push_back(s);
    if (recent_.size() > kRecentSamples) recent_.pop_front();
  }
  while (loop_.pop_swap_report(r)) {
    const SwapRecord rec{true, r.to, {}, r};
    if (r.result == SwapResult::switched && !r.final) {
      spdlog::info("swap {}: switched from {} to {}", r.id, r.from, r.to);
      // The first report of a switch is what a caller waits for; the final one replaces it.
      history_.push_back(rec);
      continue;
    }
    bool replaced = false;
    for (auto& h : history_)
      if (h.reached_loop && h.report.id == r.id) {
        h = rec;
        replaced = true;
      }
    if (!replaced) history_.push_back(rec);
    if (r.result == SwapResult::switched)
      spdlog::info("swap {}: {} -> {} settled: output step {:.4f} of hover thrust, deviation {:.4f} m, {} missed cycles",
                   r.id, r.from, r.to, r.output_step, r.deviation_m, r.missed_cycles);
    else
      spdlog::warn("swap {}: {} -> {} {}: {}", r.id, r.from, r.to, swap_result_name(r.result), r.reason);
  }
  // Destroyed here, on a non-RT thread, after the RT thread said it no longer refers to them.
  while (loop_.pop_released(gone)) owned_.erase(gone);
}

void PluginManager::run() {
  // Loading a plugin runs its code (constructors, create()) and the vetting process inherits this
  // thread's policy: both at SCHED_OTHER, so that a plugin that spins cannot take a CPU from the
  // real-time threads flightd's other threads run at.
  pthread_setname_np(pthread_self(), "flightd-plugins");
  sched_param other{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &other);
  while (true) {
    Job job;
    {
      std::unique_lock<std::mutex> l(m_);
      cv_.wait_for(l, std::chrono::milliseconds(20), [&] { return stop_ || !jobs_.empty(); });
      if (stop_) break;
      if (!jobs_.empty()) {
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
    }
    drain_loop();
    if (job.done) job.done(do_swap(job));
  }
}

std::string PluginManager::prepare_mission(const mission::Mission& m) {
  const auto& items = m.items();
  for (size_t i = 0; i < items.size(); ++i) {
    if (items[i].swap.empty()) continue;
    std::string params, why;
    if (!items[i].swap_params.empty()) {
      std::ifstream f(items[i].swap_params);
      if (!f) return "mission item " + std::to_string(i + 1) + ": cannot read swap_params " + items[i].swap_params;
      params.assign(std::istreambuf_iterator<char>(f), {});
    }
    auto p = vet_and_load(items[i].swap, params, why);
    if (!p) return "mission item " + std::to_string(i + 1) + " (swap: " + items[i].swap + ") refused: " + why;
    const LoadedPlugin* raw = p.get();
    uint32_t id = 0;
    {
      std::lock_guard<std::mutex> l(m_);
      owned_[raw] = std::move(p);
      id = next_id_++;
    }
    if (!loop_.offer_swap({raw, cfg_.policy, id, static_cast<int>(i)})) return "the loop's swap queue is full";
  }
  return {};
}

std::string PluginManager::name_of(const LoadedPlugin* p) {
  if (!p) return "";
  std::lock_guard<std::mutex> l(m_);
  auto it = owned_.find(p);
  return it == owned_.end() ? "?" : it->second->name();
}

nlohmann::json PluginManager::plugins_json() {
  const LoopSnapshot s = loop_.snapshot();
  nlohmann::json j;
  j["active"] = name_of(s.active);
  j["warm"] = name_of(s.previous);
  j["shadow"] = name_of(s.candidate);
  nlohmann::json loaded = nlohmann::json::array(), installed = nlohmann::json::array();
  {
    std::lock_guard<std::mutex> l(m_);
    for (const auto& [raw, p] : owned_) {
      std::string role = raw == s.active ? "active" : raw == s.previous ? "warm" : raw == s.candidate ? "shadow" : "prepared";
      loaded.push_back({{"name", p->name()}, {"version", p->entry().version}, {"path", p->path()}, {"role", role}});
    }
    nlohmann::json swaps = nlohmann::json::array();
    for (const auto& h : history_) swaps.push_back(record_json(h));
    j["swaps"] = swaps;
  }
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(cfg_.plugin_dir, ec))
    if (e.path().extension() == ".so") installed.push_back(e.path().stem().string());
  std::sort(installed.begin(), installed.end());
  j["loaded"] = loaded;
  j["installed"] = installed;
  return j;
}

}  // namespace flight::daemon
