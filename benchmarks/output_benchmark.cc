// The cost of a checked, durable write (common/output_file.h): write(2),
// size check, fdatasync, close, rename and fsync of the folder, against a
// plain std::ofstream and rename, for the sizes the programs write (a
// response.csv of a few hundred rows: 50 kB; a VTU piece: 500 kB).
//   build/benchmarks/output_benchmark [--benchmark_filter=...] [DIR]
#include "common/output_file.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace
{
std::string folder = "/tmp";

void checked(benchmark::State& state)
{
  const std::string text(std::size_t(state.range(0)), 'x');
  const std::string path = folder + "/output_benchmark_checked.txt";
  for (auto _ : state)
    cosserat::write_file_atomically(path, text);
  std::filesystem::remove(path);
  state.SetBytesProcessed(state.iterations() * state.range(0));
}

void plain(benchmark::State& state)
{
  const std::string text(std::size_t(state.range(0)), 'x');
  const std::string path = folder + "/output_benchmark_plain.txt";
  for (auto _ : state)
  {
    {
      std::ofstream out(path + ".tmp", std::ios::binary | std::ios::trunc);
      out << text;
    }
    std::rename((path + ".tmp").c_str(), path.c_str());
  }
  std::filesystem::remove(path);
  state.SetBytesProcessed(state.iterations() * state.range(0));
}
} // namespace

BENCHMARK(checked)->Arg(50000)->Arg(500000)->Unit(benchmark::kMicrosecond);
BENCHMARK(plain)->Arg(50000)->Arg(500000)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv)
{
  benchmark::Initialize(&argc, argv);
  if (argc > 1)
    folder = argv[1];
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
