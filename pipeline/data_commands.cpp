// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `inspect` and `convert`.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "io/dataset_reader.hpp"
#include "io/hdf5_dataset.hpp"
#include "io/r3d_file.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/export.hpp"
#include "pipeline/inspect.hpp"
#include "pipeline/paths.hpp"

namespace recur3d::pipeline {
namespace {

struct InspectOptions {
    std::vector<std::string> files;
    ConfigOptions config;
};

struct ConvertOptions {
    std::string in;
    std::string out;
    ConfigOptions config;
};

std::string format_list() {
    std::string text;
    for (const auto& f : io::supported_formats()) text += "\n  " + f;
    return text;
}

// Every file is tried, so one bad file among many still shows the others; exit 1 if any failed.
int run_inspect(const InspectOptions& options) {
    const PipelineConfig config = options.config.resolve();
    int failed = 0;
    for (const auto& path : options.files) {
        try {
            if (std::filesystem::path(path).extension() == ".r3d") {
                std::vector<io::R3dSection> sections;
                const io::R3dFile f = io::read_r3d(path, &sections);
                std::cout << r3d_report(f, sections, std::filesystem::file_size(path), path)
                          << std::flush;
                continue;
            }
            const Dataset data = io::read_dataset(path, config.input);
            std::cout << inspect_report(data, path) << std::flush;
        } catch (const std::exception& e) {
            spdlog::error("{}", e.what());
            ++failed;
        }
    }
    if (failed > 0 && options.files.size() > 1)
        spdlog::error("{} of {} inputs could not be read", failed, options.files.size());
    return failed > 0 ? 1 : 0;
}

int run_convert(const ConvertOptions& options) {
    const PipelineConfig config = options.config.resolve();
    check_export_format(options.out);
    check_output_path(options.out);
    const OutputLock lock(options.out);
    const Dataset data = io::read_dataset(options.in, config.input);
    // The effective config goes into the file, so the conversion can be repeated from it (its
    // run and render sections, which cannot change data, left out as in every data set file).
    export_dataset(options.out, data, result_yaml(config));
    spdlog::info("wrote {}: {} scans, {} points (dropped {})", options.out, data.scans.size(),
                 data.total_points(), [&] {
                     std::size_t n = 0;
                     for (const auto& s : data.scans) n += s.dropped.total();
                     return n;
                 }());
    return 0;
}

}  // namespace

void register_data_commands(CLI::App& app, const GlobalOptions& /*global*/, Action& action) {
    auto inspect_opts = std::make_shared<InspectOptions>();
    CLI::App* inspect = app.add_subcommand(
        "inspect",
        "scans, points, dropped points, bounding box, sensor pose and α of each input; "
        "the config's input: section says how to read them");
    inspect
        ->add_option("files", inspect_opts->files,
                     "scan files, folders or data sets" + format_list())
        ->required();
    inspect_opts->config.add_to(*inspect);
    inspect->callback([&action, inspect_opts] {
        action = [inspect_opts] { return run_inspect(*inspect_opts); };
    });

    auto convert_opts = std::make_shared<ConvertOptions>();
    CLI::App* convert = app.add_subcommand(
        "convert",
        "read any supported input and write it in the format the --out extension names (an .h5 "
        "data set keeps every scan's pose and the config)");
    convert->add_option("input", convert_opts->in, "scan file, folder or data set" + format_list())
        ->required();
    convert->add_option("--out,-o", convert_opts->out, "output file: " + export_formats())
        ->required();
    convert_opts->config.add_to(*convert);
    convert->callback([&action, convert_opts] {
        action = [convert_opts] { return run_convert(*convert_opts); };
    });
}

}  // namespace recur3d::pipeline
