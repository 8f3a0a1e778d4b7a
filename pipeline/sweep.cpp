// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/sweep.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "io/reader_util.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/metric_columns.hpp"
#include "pipeline/paths.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/report.hpp"

namespace recur3d::pipeline {
namespace {

[[noreturn]] void sweep_error(const std::filesystem::path& path, const std::string& problem) {
    throw std::runtime_error(path.string() + ": " + problem);
}

std::filesystem::path points_dir(const std::filesystem::path& out) { return out / "points"; }

bool in_shard(std::size_t index, const Shard& shard) { return index % shard.count == shard.index; }

// Logs also go to OUT/sweep.log (appended, so a restarted sweep keeps the night's history), at
// info level even with --quiet; the terminal keeps its level.
void add_log_file(const std::filesystem::path& path) {
    auto logger = spdlog::default_logger();
    const auto console_level = logger->level();
    for (auto& sink : logger->sinks()) sink->set_level(console_level);
    auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path.string(), false);
    file->set_level(std::min(console_level, spdlog::level::info));
    logger->sinks().push_back(file);
    logger->set_level(std::min(console_level, spdlog::level::info));
    logger->flush_on(spdlog::level::info);
}

struct PointRow {
    const SweepPoint* point = nullptr;
    bool found = false;
    io::ModelFile file;
};

// sweep.csv has every metric but the command (a sweep only learns); sweep.md a summary.
constexpr std::string_view kSweepMd[] = {
    "alphabet_size", "instances",      "compression_rate", "gzip_rate", "inliers",
    "outliers",      "inliers_2sigma", "outliers_2sigma",  "bic",       "runtime_s"};

std::vector<const MetricColumn*> sweep_csv_columns() {
    std::vector<const MetricColumn*> columns;
    for (const MetricColumn& c : kMetricColumns)
        if (c.key != "command") columns.push_back(&c);
    return columns;
}

void write_tables(const Sweep& sweep,
                  const std::filesystem::path& out,
                  const std::vector<PointRow>& rows) {
    const auto csv_columns = sweep_csv_columns();
    std::vector<std::string> csv_headers{"point"};
    csv_headers.insert(csv_headers.end(), sweep.keys.begin(), sweep.keys.end());
    csv_headers.emplace_back("status");
    for (const MetricColumn* c : csv_columns) csv_headers.emplace_back(c->key);
    std::ostringstream csv;
    csv << csv_row(csv_headers);

    std::vector<std::string> md_headers{"point"};
    for (const auto& k : sweep.keys) md_headers.push_back(md_cell(k));
    for (const std::string_view key : kSweepMd) md_headers.emplace_back(metric_column(key).header);
    std::ostringstream md;
    md << "# Sweep " << sweep.path.filename().string() << "\n\n"
       << "- made by `recur3d sweep` (report written " << now_utc() << ")\n"
       << "- machine: " << machine_description()
       << "; threads: " << tbb::this_task_arena::max_concurrency()
       << "\n- commit (when the report was written): " << source_commit()
       << "\n- input: " << sweep.input.source
       << (sweep.input.max_scans > 0 ? fmt::format(" (first {} scans)", sweep.input.max_scans) : "")
       << "; " << sweep.points.size() << " points\n\n"
       << "Inliers/outliers at sigma are the paper's definition; at 2 sigma, one beam spacing. "
          "Runtime is each point's own learn + reduce + metrics time.\n\n"
       << md_header(md_headers);

    for (const PointRow& r : rows) {
        const SweepPoint& p = *r.point;
        std::vector<std::string> fields{p.name};
        std::vector<std::string> cells{p.name};
        for (const auto& [key, value] : p.values) {
            fields.push_back(value);
            cells.push_back(md_cell(value));
        }
        if (!r.found) {
            fields.emplace_back("missing");
            fields.resize(csv_headers.size());
            cells.emplace_back("missing");
            cells.resize(md_headers.size());
            csv << csv_row(fields);
            md << md_row(cells);
            continue;
        }
        const RunNumbers n = RunNumbers::of_file(r.file);
        // Shortest round-trip formatting: the CSV holds exactly the model file's numbers.
        fields.emplace_back("done");
        for (const MetricColumn* c : csv_columns) fields.push_back(csv_text(c->value(n)));
        for (const std::string_view key : kSweepMd) {
            const MetricColumn& c = metric_column(key);
            cells.push_back(md_text(c, c.value(n)));
        }
        csv << csv_row(fields);
        md << md_row(cells);
    }
    io::write_file_atomic((out / "sweep.csv").string(), csv.str());
    io::write_file_atomic((out / "sweep.md").string(), md.str());
}

Experiment point_experiment(const Sweep& sweep,
                            const SweepPoint& p,
                            const std::filesystem::path& out,
                            bool show_progress) {
    Experiment e;
    e.name = p.name;
    e.input = sweep.input;
    e.config = p.config;
    e.files = experiment_files(points_dir(out), p.name);
    if (!sweep.pictures) {  // the model file alone
        e.files.ply.clear();
        e.files.recon_png.clear();
        e.files.original_png.clear();
        e.files.words_png.clear();
    }
    e.reuse_finished = true;
    e.resume = ResumePolicy::kAuto;
    e.show_progress = show_progress;
    return e;
}

}  // namespace

Sweep load_sweep(const std::filesystem::path& path) {
    const YAML::Node root = load_yaml_file(path, "sweep file");
    Sweep sweep;
    sweep.path = path;
    const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
    PipelineConfig base;
    std::vector<std::vector<std::string>> values;
    try {
        check_known_keys(root, {"input", "base", "set", "max_scans", "pictures", "grid"}, path, "");
        if (!root["input"]) sweep_error(path, "needs input");
        sweep.input.source = resolve_input_source(root["input"].as<std::string>(), dir);
        sweep.input.max_scans = root["max_scans"].as<std::size_t>(0);
        sweep.pictures = root["pictures"].as<bool>(false);
        if (root["base"]) base = load_config_file((dir / root["base"].as<std::string>()).string());
        if (root["set"])
            for (const auto& o : root["set"].as<std::vector<std::string>>())
                apply_override(base, o, path.string() + " (set: " + o + ")");
        const YAML::Node grid = root["grid"];
        if (!grid || !grid.IsMap() || grid.size() == 0)
            sweep_error(path, "grid: expected a mapping of config keys to lists of values");
        for (const auto& kv : grid) {
            const std::string key = kv.first.as<std::string>();
            if (!kv.second.IsSequence() || kv.second.size() == 0)
                sweep_error(path, "grid: " + key + ": expected a non-empty list of values");
            sweep.keys.push_back(key);
            values.push_back(kv.second.as<std::vector<std::string>>());
        }
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(path.string() + ": " + e.what());
    }
    // The full grid, first key slowest (odometer order).
    std::size_t total = 1;
    for (const auto& v : values) total *= v.size();
    for (std::size_t i = 0; i < total; ++i) {
        SweepPoint p;
        p.index = i;
        p.name = fmt::format("p{:03}", i);
        p.config = base;
        std::size_t rest = i;
        std::vector<std::size_t> digit(values.size());
        for (std::size_t k = values.size(); k-- > 0;) {
            digit[k] = rest % values[k].size();
            rest /= values[k].size();
        }
        for (std::size_t k = 0; k < values.size(); ++k) {
            const std::string& value = values[k][digit[k]];
            p.values.emplace_back(sweep.keys[k], value);
            apply_override(p.config, sweep.keys[k] + "=" + value,
                           path.string() + " (grid: " + sweep.keys[k] + ": " + value + ")");
        }
        validate(p.config, path.string() + " point " + p.name);
        sweep.points.push_back(std::move(p));
    }
    return sweep;
}

Shard parse_shard(const std::string& text) {
    const auto slash = text.find('/');
    std::size_t used_i = 0, used_n = 0;
    Shard s;
    try {
        if (slash == std::string::npos) throw std::invalid_argument("no slash");
        s.index = std::stoul(text.substr(0, slash), &used_i);
        s.count = std::stoul(text.substr(slash + 1), &used_n);
    } catch (const std::exception&) {
        throw std::invalid_argument("--shard " + text + ": expected I/N, e.g. 0/4");
    }
    if (used_i != slash || used_n != text.size() - slash - 1 || s.count == 0 || s.index >= s.count)
        throw std::invalid_argument("--shard " + text + ": expected I/N with 0 <= I < N");
    return s;
}

std::size_t run_sweep(const Sweep& sweep, const SweepOptions& options) {
    std::filesystem::create_directories(options.out);
    std::vector<const SweepPoint*> mine;
    for (const SweepPoint& p : sweep.points)
        if (in_shard(p.index, options.shard)) mine.push_back(&p);
    spdlog::info("sweep {}: {} points{}, output {}", sweep.path.string(), sweep.points.size(),
                 options.shard.count > 1
                     ? fmt::format(", shard {}/{} runs {} of them", options.shard.index,
                                   options.shard.count, mine.size())
                     : "",
                 options.out.string());
    const auto start = std::chrono::steady_clock::now();
    std::size_t done = 0, ran = 0;
    double run_seconds = 0.0;
    for (const SweepPoint* p : mine) {
        std::string params;
        for (const auto& [k, v] : p->values) params += (params.empty() ? "" : ", ") + k + "=" + v;
        spdlog::info("sweep: point {} ({}/{}): {}", p->name, done + 1, mine.size(), params);
        const auto t0 = std::chrono::steady_clock::now();
        const ExperimentResult r = run_experiment(
            point_experiment(sweep, *p, options.out, options.show_progress), options.out / "data");
        ++done;
        if (!r.reused) {
            ++ran;
            run_seconds +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        // ETA from the points run in this session (reused ones cost nothing).
        const double per_point = ran > 0 ? run_seconds / static_cast<double>(ran) : 0.0;
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        spdlog::info("sweep: {}/{} points done, {} elapsed{}", done, mine.size(),
                     Progress::format_duration(elapsed),
                     ran > 0 ? ", ETA " + Progress::format_duration(
                                              per_point * static_cast<double>(mine.size() - done))
                             : "");
    }
    if (options.shard.count == 1) {
        write_sweep_report(sweep, options.out, {}, options.plots);
    } else {
        spdlog::info(
            "sweep: shard {}/{} finished; when all shards are done, run recur3d sweep "
            "--merge to write the table",
            options.shard.index, options.shard.count);
    }
    return ran;
}

std::size_t write_sweep_report(const Sweep& sweep,
                               const std::filesystem::path& out,
                               const std::vector<std::filesystem::path>& extra_dirs,
                               bool plots) {
    std::filesystem::create_directories(out);
    std::vector<PointRow> rows;
    std::size_t missing = 0;
    for (const SweepPoint& p : sweep.points) {
        PointRow row;
        row.point = &p;
        std::vector<std::filesystem::path> dirs{out};
        dirs.insert(dirs.end(), extra_dirs.begin(), extra_dirs.end());
        for (const auto& d : dirs) {
            const auto model = experiment_files(points_dir(d), p.name).model;
            if (!std::filesystem::exists(model)) continue;
            row.file = io::read_model_file(model.string());
            // The config may differ only where encoding would change it, and sweeps learn.
            if (!same_config(row.file.config_yaml, p.config))
                throw std::runtime_error(model.string() + " was made with another config than " +
                                         "point " + p.name + " of " + sweep.path.string());
            row.found = true;
            break;
        }
        if (!row.found) {
            ++missing;
            spdlog::warn("sweep: point {} has no model file yet", p.name);
        }
        rows.push_back(std::move(row));
    }
    write_tables(sweep, out, rows);
    if (plots)
        run_python_script("plot_sweep.py",
                          {(out / "sweep.csv").string(), "--out", (out / "plots").string()});
    spdlog::info("sweep: wrote {}/sweep.csv and sweep.md ({} of {} points{})", out.string(),
                 sweep.points.size() - missing, sweep.points.size(),
                 missing > 0 ? ", the others marked missing" : "");
    return missing;
}

void register_sweep_command(CLI::App& app, const GlobalOptions& global, Action& action) {
    struct Options {
        std::string config;
        std::string out;
        std::string shard = "0/1";
        bool merge = false;
        std::vector<std::string> from;
        bool no_plots = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "sweep",
        "run a grid of configs (e.g. delta x lambda) on one data set: learn + reduce + evaluate "
        "per point, then one table and plots; restartable, shardable");
    cmd->add_option("--config,-c", o->config, "sweep file (YAML: input, base, set, grid)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--out,-o", o->out, "output folder, e.g. results/sweeps/NAME")->required();
    cmd->add_option("--shard", o->shard, "run every N-th point starting at I (I/N, 0 <= I < N)");
    cmd->add_flag("--merge", o->merge,
                  "run nothing: collect the points' model files into sweep.csv/.md and plots");
    cmd->add_option(
        "--from", o->from,
        "with --merge: further output folders holding shards' points/ (default: --out)");
    cmd->add_flag("--no-plots", o->no_plots, "skip the matplotlib plots");
    cmd->callback([o, &global, &action] {
        action = [o, &global] {
            const Sweep sweep = load_sweep(o->config);
            SweepOptions options;
            options.out = o->out;
            try {
                options.shard = parse_shard(o->shard);
            } catch (const std::invalid_argument& e) {
                throw UsageError(e.what());
            }
            options.show_progress = !global.quiet;
            options.plots = !o->no_plots;
            check_output_folder(options.out);
            add_log_file(options.out / "sweep.log");
            if (o->merge) {
                std::vector<std::filesystem::path> dirs(o->from.begin(), o->from.end());
                const std::size_t missing =
                    write_sweep_report(sweep, options.out, dirs, options.plots);
                return missing == 0 ? 0 : 1;
            }
            if (!o->from.empty()) throw UsageError("--from goes with --merge");
            run_sweep(sweep, options);
            return 0;
        };
    });
}

}  // namespace recur3d::pipeline
