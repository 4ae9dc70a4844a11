#pragma once
// A DDS domain id of one's own on this host: launchers and tests that run side by side each take
// the first free id of a range, held by an flock()ed file under /tmp for as long as the lease
// lives (the kernel drops the lock when the process dies, so a crash never leaks an id).
#include <string>

namespace flight::dds {

class DomainLease {
 public:
  // Tries ids lo..hi starting at a pid-dependent offset. domain() is -1 if all were taken.
  DomainLease(int lo, int hi);
  ~DomainLease();
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;
  [[nodiscard]] int domain() const { return domain_; }

 private:
  int fd_ = -1;
  int domain_ = -1;
};

}  // namespace flight::dds
