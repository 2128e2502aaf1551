// Throughput of the .pri reader (issue 2: at least 100 MB/s on the project
// machine).  Generates a `huge` city scene into a temporary file, then reads it
// into a sink that only counts (the parser alone) and into a Scene (parser plus
// storage).  The bytes/s column is the answer.
//
//   build/benchmarks/pri_reader_bench [--segments=N] [google benchmark flags]
//
// N defaults to 2,000,000 segments (about 26 MB); the CTest smoke run uses a
// tiny N and a tiny minimum time.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/io/pri_writer.h"
#include "tiled_ecm/src/gen/generator.h"

namespace {

std::string g_path;
std::uintmax_t g_bytes = 0;

void read_counting(benchmark::State& state) {
  for (auto _ : state) {
    tecm::CountingSink sink;
    tecm::Status s = tecm::read_pri_file(g_path, sink);
    if (!s.ok()) state.SkipWithError(s.to_string().c_str());
    benchmark::DoNotOptimize(sink.counts.segments);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * g_bytes));
}
BENCHMARK(read_counting)->Unit(benchmark::kMillisecond)->UseRealTime();

void read_into_scene(benchmark::State& state) {
  for (auto _ : state) {
    tecm::Scene scene;
    tecm::Status s = tecm::read_pri_file(g_path, scene);
    if (!s.ok()) state.SkipWithError(s.to_string().c_str());
    benchmark::DoNotOptimize(scene.counts().segments);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * g_bytes));
}
BENCHMARK(read_into_scene)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t segments = 2000000;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--segments=", 11) == 0) {
      segments = std::stoull(argv[i] + 11);
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      break;
    }
  }
  g_path = (std::filesystem::temp_directory_path() / ("tecm_bench_" + std::to_string(::getpid()) + ".pri")).string();
  tecm::gen::GenConfig config;
  config.family = tecm::gen::Family::huge;
  config.size = segments;
  tecm::Status s = tecm::write_pri_file(g_path, [&](tecm::SceneSink& sink) { return tecm::gen::generate(config, sink); });
  if (!s.ok()) {
    std::fprintf(stderr, "pri_reader_bench: %s\n", s.to_string().c_str());
    return 1;
  }
  g_bytes = std::filesystem::file_size(g_path);
  std::printf("input: huge %llu -> %s, %.1f MB\n", static_cast<unsigned long long>(segments), g_path.c_str(),
              static_cast<double>(g_bytes) / 1e6);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove(g_path);
  return 0;
}
