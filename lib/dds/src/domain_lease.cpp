#include "flight/dds/domain_lease.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace flight::dds {

DomainLease::DomainLease(int lo, int hi) {
  const int n = hi - lo + 1;
  if (n <= 0) return;
  const int start = static_cast<int>(getpid() % n);
  for (int i = 0; i < n; ++i) {
    const int d = lo + (start + i) % n;
    const std::string path = "/tmp/flight-dds-domain-" + std::to_string(d) + ".lock";
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) {
      fd_ = fd;
      domain_ = d;
      return;
    }
    close(fd);
  }
}

DomainLease::~DomainLease() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace flight::dds
