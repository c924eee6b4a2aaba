#include "tidepile/core/machine.hpp"

#include <sched.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace tidepile {

std::optional<double> idle_cpu_seconds() {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (::sched_getaffinity(0, sizeof allowed, &allowed) != 0) return std::nullopt;
  std::FILE* stat = std::fopen("/proc/stat", "r");
  if (stat == nullptr) return std::nullopt;
  const double tick_s = 1.0 / static_cast<double>(::sysconf(_SC_CLK_TCK));
  double idle_s = 0;
  bool any = false;
  char line[512];
  while (std::fgets(line, sizeof line, stat) != nullptr) {
    // "cpuN user nice system idle iowait ...", after the machine's total line "cpu  ..."
    int cpu = -1;
    unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0;
    if (std::strncmp(line, "cpu", 3) != 0) break;
    if (line[3] == ' ') continue;  // the machine's total
    if (std::sscanf(line, "cpu%d %llu %llu %llu %llu %llu", &cpu, &user, &nice, &system, &idle, &iowait) != 6) continue;
    if (cpu < 0 || cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed)) continue;
    // niced work (a background build) gives way to ours: its time counts as free
    idle_s += static_cast<double>(nice + idle + iowait) * tick_s;
    any = true;
  }
  std::fclose(stat);
  return any ? std::optional<double>(idle_s) : std::nullopt;
}

std::optional<double> physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::nullopt;
  return static_cast<double>(pages) * static_cast<double>(page);
}

}  // namespace tidepile
