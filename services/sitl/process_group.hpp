#pragma once
// The processes of one simulated vehicle: started with posix_spawn (each with its output in a
// log file), watched, and stopped together: SIGTERM, then SIGKILL after a grace period.
#include <atomic>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <sys/types.h>
#include <utility>
#include <vector>

#include "flight/dds/domain_lease.hpp"
#include "flight/dds/participant.hpp"

namespace flight::sitl {

struct Child {
  std::string name;
  pid_t pid = -1;
  std::string log_path;
  bool exited = false;
  int status = 0;  // as from waitpid
};

class ProcessGroup {
 public:
  ~ProcessGroup() { stop(); }
  // Returns an empty string on success.
  std::string spawn(const std::string& name, const std::vector<std::string>& argv, const std::string& log_path);
  // Reaps children that exited; returns the first one that exited since the last call, or nullptr.
  const Child* poll();
  // SIGTERM all, wait up to grace_s, then SIGKILL the rest. Returns the names of those killed.
  std::vector<std::string> stop(double grace_s = 3.0);
  [[nodiscard]] const std::vector<Child>& children() const { return children_; }
  // After stop(): the group is empty again, ready for a new start.
  void forget() { children_.clear(); }

 private:
  std::vector<Child> children_;
};

std::string describe_exit(int status);
std::string tail_of(const std::string& path, int lines);
// Renames each child's log to LOG.stalled-N, so that a new start does not overwrite it.
void keep_logs_of_stalled_start(const ProcessGroup& group, int n);
// Ends start n of a flight that stalled, so that it can be made again from nothing: stops every
// group, keeps their logs (LOG.stalled-n), empties the groups, then waits until `matched` (the
// launcher's own readers' matches) is 0, at most 5 s, and 2 s more. The new processes take the
// old ones' participant ids, hence their ports: started at once, a stream to the launcher
// stopped mid-flight in 3 of 8 tries (a repair request sent to the old port, we think); after
// every old writer had left and 2 s more (the shared-memory transport checks its ports once a
// second) it did not in 20.
void end_stalled_start(std::initializer_list<ProcessGroup*> groups, int n, const std::function<int()>& matched,
                       const std::atomic<bool>& stop);
// Why `failed` stopped, and how every other process's log ends: a stalled neighbour is as often
// the cause as the process that gave up waiting for it.
std::string failure_report(const ProcessGroup& group, const Child& failed, int lines = 8);
// For a new start on a domain of its own, so that nothing of a stalled start (its ports, what the
// launcher's participant knew of it) can reach into it: restarted on the same domain, a new
// start's streams reached flight-sitl incompletely. Takes the next free lease of 10..39, closes
// the launcher's readers, makes its participant `name` anew there and opens the readers on it,
// points every process's --domain and FLIGHT_DOMAIN_ID at it. With no free domain nothing
// changes. False (err filled) if the new participant or a reader cannot be made.
using ProcessList = std::vector<std::pair<std::string, std::vector<std::string>>>;
bool move_to_fresh_domain(std::unique_ptr<dds::Participant>& participant, const std::string& name,
                          std::unique_ptr<dds::DomainLease>& lease, int& domain, ProcessList& procs,
                          const std::function<void()>& close_readers, const std::function<bool()>& open_readers,
                          std::string& err);
// For a flight that stopped making progress with nobody exiting: each process still running,
// what the kernel says it is doing (run state, CPU time, where it sleeps) and how its log ends.
// A process that spins shows as R with its CPU time growing; one blocked on a lock as S in
// futex_wait; one whose log is empty never got past creating its participant.
std::string running_report(const ProcessGroup& group, int lines = 3);

}  // namespace flight::sitl
