// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Speed of the compact file (issue 12's targets: decompress ≥ 5 M points/s, compress with a
// known alphabet ≥ 1 M points/s on 2 cores), in points of the original per second:
//   Decode/S          parse + decode the .r3d bytes to world-frame points (no file I/O)
//   EncodeDirect/S    compress with every point coded directly (codec.words none, the default)
//   EncodeAlphabet/S  compress with a known alphabet (features, placing the words, residual)
//   EncodeAlphabetLearner/S  the same through the learner (codec.known_alphabet = learner)
// S: 0 = the simulated corridor_person preset, 1/2/3 = room_scan1, KITTI 000000, 3DTK scan000
// from ../shared/data/real (skipped when absent); 4/5 = the KITTI and 3DTK folders (6 and 3
// scans: a data set, scans coded in parallel) with the alphabet learned on their first scan
// (scenes 2 and 3), as a user encodes a set with an alphabet learned once. Run and compare the
// medians:
//   build/tests/codec_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "io/dataset_reader.hpp"
#include "io/memory_limit.hpp"
#include "io/model_file.hpp"
#include "io/r3d_file.hpp"
#include "pipeline/compress.hpp"
#include "pipeline/config.hpp"
#include "sim/simulator.hpp"

namespace recur3d::pipeline {
namespace {

namespace fs = std::filesystem;

struct Scene {
    bool present = false;
    std::string name;
    std::string path;  // what compress reads (and records)
    PipelineConfig config;
    Dataset data;
    std::vector<std::uint8_t> r3d;
    std::string alphabet_model;  // a model file whose alphabet the scene is encoded with
};

const fs::path kReal = fs::path(RECUR3D_SOURCE_DIR) / ".." / "shared" / "data" / "real";

Scene& scene(std::int64_t index) {
    static std::map<std::int64_t, Scene> cache;
    auto it = cache.find(index);
    if (it != cache.end()) return it->second;
    Scene& s = cache[index];
    const fs::path tmp = fs::temp_directory_path() / "recur3d_codec_bench";
    fs::create_directories(tmp);
    struct Real {
        const char* name;
        const char* file;
        const char* config;
        std::int64_t alphabet_of = -1;  // the scene whose alphabet this one is encoded with
    };
    static const Real reals[] = {
        {"room_scan1", "pcl_room_scans/room_scan1.pcd", "real_pcl_room.yaml"},
        {"kitti_000000", "kitti_hdl64_patchwork/000000.bin", "real_kitti.yaml"},
        {"3dtk_scan000", "3dtk_example_scans/scan000.3d", "real_3dtk.yaml"},
        {"kitti_6_scans", "kitti_hdl64_patchwork", "real_kitti.yaml", 2},
        {"3dtk_3_scans", "3dtk_example_scans", "real_3dtk.yaml", 3},
    };
    if (index == 0) {
        s.name = "corridor_person";
        s.data = simulate_preset("corridor_person", 1, SimulatorConfig{});
        s.path = "preset:corridor_person";
    } else {
        const Real& r = reals[index - 1];
        s.name = r.name;
        s.path = (kReal / r.file).string();
        if (!fs::exists(s.path)) return s;
        s.config = load_config_file((fs::path(RECUR3D_SOURCE_DIR) / "configs" / r.config).string());
        s.data = io::read_dataset(s.path, s.config.input);
    }
    s.present = true;
    CompressRequest request;
    request.input_path = s.path;
    request.show_progress = false;
    s.r3d = compress_dataset(s.data, s.config, request).compact.bytes;
    if (index > 0 && reals[index - 1].alphabet_of >= 0) {
        s.alphabet_model = scene(reals[index - 1].alphabet_of).alphabet_model;
        return s;
    }
    // The alphabet: a short learning run on the scene itself. Under the bytes criterion no word
    // pays on these scenes and the alphabet would be empty, which measures no matching at all;
    // the likelihood criterion (the paper's) learns a few words, which is what encoding with a
    // known alphabet has to match against.
    PipelineConfig learn = s.config;
    learn.learning.max_candidates = 40;
    learn.learning.candidates_per_round = 8;
    learn.codec.words = codec::WordMode::kLearn;
    learn.codec.bytes_criterion = false;
    request.model_path = (tmp / (s.name + "_alphabet.h5")).string();
    request.resume = ResumePolicy::kAuto;
    fs::remove(request.model_path);
    compress_dataset(s.data, learn, request);
    s.alphabet_model = request.model_path;
    return s;
}

// Points per second, and a label: the scene, its points and `what` (default: the direct file's
// bytes).
void set_rate(benchmark::State& state, const Scene& s, std::string what = "") {
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            static_cast<std::int64_t>(s.data.total_points()));
    if (what.empty()) what = std::to_string(s.r3d.size()) + " bytes";
    state.SetLabel(s.name + ", " + std::to_string(s.data.total_points()) + " points, " + what);
}

void Decode(benchmark::State& state) {
    const Scene& s = scene(state.range(0));
    if (!s.present) return state.SkipWithError("../shared/data/real is absent");
    for (auto _ : state) {
        const Dataset d = decompress(io::parse_r3d(s.r3d, s.name));
        benchmark::DoNotOptimize(d.scans.data());
    }
    set_rate(state, s);
}

void EncodeDirect(benchmark::State& state) {
    const Scene& s = scene(state.range(0));
    if (!s.present) return state.SkipWithError("../shared/data/real is absent");
    CompressRequest request;
    request.input_path = s.path;
    request.show_progress = false;
    for (auto _ : state) {
        const auto out = compress_dataset(s.data, s.config, request);
        benchmark::DoNotOptimize(out.compact.bytes.data());
    }
    set_rate(state, s);
}

// compress --alphabet as configured: codec.known_alphabet place (the default) or learner.
void encode_alphabet(benchmark::State& state, codec::KnownAlphabet how) {
    const Scene& s = scene(state.range(0));
    if (!s.present) return state.SkipWithError("../shared/data/real is absent");
    CompressRequest request;
    request.input_path = s.path;
    request.alphabet_path = s.alphabet_model;
    request.model_path =
        (fs::temp_directory_path() / "recur3d_codec_bench" / (s.name + "_enc.h5")).string();
    request.show_progress = false;
    PipelineConfig config = s.config;
    config.codec.known_alphabet = how;
    std::size_t instances = 0, bytes = 0;
    for (auto _ : state) {
        const auto out = compress_dataset(s.data, config, request);
        benchmark::DoNotOptimize(out.compact.bytes.data());
        instances = out.instances;
        bytes = out.compact.bytes.size();
    }
    // The file stores no alphabet when no instance pays: the words are the model file's.
    const std::size_t words = io::read_alphabet(s.alphabet_model).words.size();
    set_rate(state, s,
             "alphabet of " + std::to_string(words) + " words, " + std::to_string(instances) +
                 " instances, " + std::to_string(bytes) + " bytes");
}

void EncodeAlphabet(benchmark::State& state) {
    encode_alphabet(state, codec::KnownAlphabet::kPlace);
}

void EncodeAlphabetLearner(benchmark::State& state) {
    encode_alphabet(state, codec::KnownAlphabet::kLearner);
}

BENCHMARK(Decode)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(EncodeDirect)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(EncodeAlphabet)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(EncodeAlphabetLearner)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace recur3d::pipeline

// BENCHMARK_MAIN with the allocator set up as recur3d's main does.
int main(int argc, char** argv) {
    recur3d::io::tune_allocator();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
