// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Feature extraction throughput (points/s) on the corridor_person preset and on the real
// room_scan1.pcd (min range 0.5 m). Run: scripts/bench_features.sh
// AlphaCheck/S/M: the settings check's α estimate (estimate_alpha on M samples; 500 as
// pipeline/sanity.cpp runs it on every compress) on S = 0/1/2: room_scan1, KITTI 000000, 3DTK
// scan000 read with their configs/real_*.yaml.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "io/dataset_reader.hpp"
#include "pipeline/config.hpp"
#include "sim/simulator.hpp"
#include "stages/alpha_estimation.hpp"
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

void BM_AlphaCheck(benchmark::State& state) {
    static const char* const files[][2] = {{"pcl_room_scans/room_scan1.pcd", "real_pcl_room.yaml"},
                                           {"kitti_hdl64_patchwork/000000.bin", "real_kitti.yaml"},
                                           {"3dtk_example_scans/scan000.3d", "real_3dtk.yaml"}};
    const auto* f = files[state.range(0)];
    const std::string root = std::string(RECUR3D_SOURCE_DIR);
    const std::string path = root + "/../shared/data/real/" + f[0];
    if (!std::filesystem::exists(path)) {
        state.SkipWithError(("real data not found at " + path).c_str());
        for (auto _ : state) {
        }
        return;
    }
    const auto config = pipeline::load_config_file(root + "/configs/" + f[1]);
    const Dataset data = io::read_dataset(path, config.input);
    const auto samples = static_cast<std::size_t>(state.range(1));
    AlphaEstimate e;
    for (auto _ : state) {
        e = estimate_alpha(data.scans.front(), samples);
        benchmark::DoNotOptimize(e);
    }
    state.counters["alpha_h_deg"] = e.alpha_h_rad * 180.0 / 3.14159265358979323846;
    state.counters["alpha_v_deg"] = e.alpha_v_rad * 180.0 / 3.14159265358979323846;
    state.counters["points"] = static_cast<double>(data.total_points());
}

}  // namespace

BENCHMARK(BM_AlphaCheck)
    ->ArgsProduct({{0, 1, 2}, {500, 2000}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CorridorPerson)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RoomScan1)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK_MAIN();
