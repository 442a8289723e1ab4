// The machine and the date, recorded with every benchmark result.
#pragma once

#include <tbb/info.h>

#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace geotrace::bench {

// The CPU's model name from /proc/cpuinfo ("unknown" where there is none).
inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

// {"cpu", "cores", "date" (UTC, YYYY-MM-DD)}.
inline nlohmann::json machine_json() {
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  return {{"cpu", cpu_model()}, {"cores", tbb::info::default_concurrency()}, {"date", date}};
}

}  // namespace geotrace::bench
