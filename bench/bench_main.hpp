#pragma once
// Shared by the benchmark binaries: case-name pieces and a main() that defaults to a shorter
// --benchmark_min_time than Google Benchmark's 0.5 s.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace sphmix_bench {

/// "1e3" … "1e6" for the nominal sizes the benchmarks use.
inline const char* nominal_name(long n) {
  switch (n) {
    case 1000:
      return "1e3";
    case 10000:
      return "1e4";
    case 100000:
      return "1e5";
    default:
      return "1e6";
  }
}

/// Registers the cases (`register_cases()`), then runs them. Unless the command line sets
/// --benchmark_min_time, each small case is measured for `min_time` (e.g. "0.1") seconds.
template <class Register>
int run(int argc, char** argv, const char* min_time, Register&& register_cases) {
  std::vector<char*> args(argv, argv + argc);
  std::string flag = std::string("--benchmark_min_time=") + min_time;
  const bool has_min_time = std::any_of(args.begin(), args.end(),
                                        [](const char* a) { return std::strncmp(a, "--benchmark_min_time", 20) == 0; });
  if (!has_min_time) args.insert(args.begin() + 1, flag.data());
  int n = static_cast<int>(args.size());
  register_cases();
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace sphmix_bench
