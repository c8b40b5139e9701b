#pragma once
// Ipopt 3.11 is not thread-safe: every solve in this library holds this mutex.
#include <mutex>

namespace tubewalk::planning {
std::mutex& ipoptMutex();
}  // namespace tubewalk::planning
