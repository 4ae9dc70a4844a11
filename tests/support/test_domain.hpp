#pragma once
// A DDS domain id of [lo, hi] that no other process on this host holds while this test process
// lives: a flight::dds::DomainLease (an flock per id, the one flight-sitl takes). Tests side by
// side (ctest -j2) used to take lo + pid % n from ranges that overlap, and two of them could
// draw the same id and hear each other's processes.
#include <map>
#include <memory>
#include <utility>

#include "flight/dds/domain_lease.hpp"

namespace flight::test {

inline int leased_domain(int lo, int hi) {
  static std::map<std::pair<int, int>, std::unique_ptr<flight::dds::DomainLease>> leases;
  auto& lease = leases[{lo, hi}];
  if (!lease) lease = std::make_unique<flight::dds::DomainLease>(lo, hi);
  return lease->domain();
}

}  // namespace flight::test
