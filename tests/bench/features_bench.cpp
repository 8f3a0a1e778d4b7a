// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Feature extraction throughput (points/s) on the corridor_person preset and on the real
// room_scan1.pcd (min range 0.5 m). Run: scripts/bench_features.sh
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "io/dataset_reader.hpp"
#include "sim/simulator.hpp"
#include "stages/feature_extraction.hpp"

namespace {

using namespace recur3d;

void run(benchmark::State& state, const Dataset& data) {
    const FeatureConfig config;
    std::size_t features = 0;
    for (auto _ : state) {
        const DatasetFeatures f = extract_features(data, config);
        features = f.features.size();
        benchmark::DoNotOptimize(features);
    }
    state.counters["points"] = static_cast<double>(data.total_points());
    state.counters["features"] = static_cast<double>(features);
    state.counters["points_per_s"] = benchmark::Counter(
        static_cast<double>(data.total_points()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_CorridorPerson(benchmark::State& state) {
    static const Dataset data = simulate_preset("corridor_person", 1, SimulatorConfig{});
    run(state, data);
}

void BM_RoomScan1(benchmark::State& state) {
    const std::string path =
        std::string(RECUR3D_SOURCE_DIR) + "/../shared/data/real/pcl_room_scans/room_scan1.pcd";
    if (!std::filesystem::exists(path)) {
        state.SkipWithError(("real data not found at " + path).c_str());
        for (auto _ : state) {
        }
        return;
    }
    static const Dataset data = [&] {
        io::InputConfig input;
        input.min_range_m = 0.5;
        return io::read_dataset(path, input);
    }();
    run(state, data);
}

}  // namespace

BENCHMARK(BM_CorridorPerson)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RoomScan1)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK_MAIN();
