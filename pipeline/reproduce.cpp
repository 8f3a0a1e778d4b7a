// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/reproduce.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <ctime>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "io/reader_util.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/metric_columns.hpp"
#include "pipeline/paper.hpp"
#include "pipeline/paths.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/report.hpp"
#include "pipeline/view_command.hpp"

namespace recur3d::pipeline {
namespace {

[[noreturn]] void plan_error(const std::filesystem::path& path,
                             const std::string& where,
                             const std::string& problem) {
    throw std::runtime_error(path.string() + ": " + where + ": " + problem);
}

QuickSettings parse_quick(const YAML::Node& node,
                          const std::filesystem::path& path,
                          const std::string& where) {
    QuickSettings q;
    if (!node) return q;
    check_known_keys(node, {"set", "max_scans"}, path, where);
    if (node["set"]) q.overrides = node["set"].as<std::vector<std::string>>();
    if (node["max_scans"]) q.max_scans = node["max_scans"].as<std::size_t>();
    return q;
}

std::string config_label(const PlanEntry& e, bool quick, const QuickSettings& global_quick) {
    std::string s =
        e.config.empty() ? "defaults" : std::filesystem::path(e.config).filename().string();
    for (const auto& o : e.overrides) s += " " + o;
    if (quick) {
        for (const auto& o : global_quick.overrides) s += " " + o;
        for (const auto& o : e.quick.overrides) s += " " + o;
    }
    if (!e.alphabet_from.empty()) s += " (alphabet of " + e.alphabet_from + ")";
    return s;
}

struct RunInfo {
    std::string when, machine, commit, plan;
    int threads = 0;
    bool quick = false;
    double wall_s = 0.0;
    std::string quick_settings;
};

std::string header(const std::string& title, const RunInfo& info) {
    std::ostringstream o;
    o << "# " << title << (info.quick ? " (QUICK run: reduced budgets, not the paper's)" : "")
      << "\n\n"
      << "- made by `recur3d reproduce" << (info.quick ? " --quick" : "") << "` on " << info.when
      << "\n- machine: " << info.machine << "; threads: " << info.threads
      << "\n- commit: " << info.commit << "; plan: " << info.plan
      << "\n- wall time of the experiments run now: " << Progress::format_duration(info.wall_s)
      << "\n";
    if (info.quick) o << "- quick settings: " << info.quick_settings << "\n";
    o << "\n";
    return o.str();
}

// table1.csv's metric columns (the input's point count has always been "points" there) and
// the paper's columns after them (paper_ + name).
constexpr ReportColumn kTable1Csv[] = {
    {"data_points", "points"}, {"command"},   {"alphabet_size"}, {"delta_m"},  {"instances"},
    {"compression_rate"},      {"gzip_rate"}, {"inliers"},       {"outliers"}, {"inliers_2sigma"},
    {"outliers_2sigma"},       {"bic"},       {"runtime_s"}};
constexpr ReportColumn kTable1PaperCsv[] = {
    {"alphabet_size"}, {"delta_m"}, {"instances"}, {"compression_rate"},
    {"gzip_rate"},     {"inliers"}, {"outliers"},  {"runtime_s", "runtime"}};
// table1.md's and rebuild.md's metric columns.
constexpr ReportColumn kTable1Md[] = {
    {"alphabet_size"}, {"delta_m"},  {"instances"},      {"compression_rate"}, {"gzip_rate"},
    {"inliers"},       {"outliers"}, {"inliers_2sigma"}, {"outliers_2sigma"},  {"runtime_s"}};
constexpr ReportColumn kRebuildMd[] = {{"alphabet_size"},  {"instances"}, {"compression_rate"},
                                       {"inliers"},        {"outliers"},  {"inliers_2sigma"},
                                       {"outliers_2sigma"}};

// Cells of a skipped or missing row: the given ones, then empty up to the header's width.
std::vector<std::string> padded(std::vector<std::string> cells, std::size_t width) {
    cells.resize(width);
    return cells;
}

void write_table1(const std::filesystem::path& out,
                  const std::vector<ReproduceRow>& rows,
                  const RunInfo& info,
                  const QuickSettings& global_quick) {
    std::vector<std::string> md_headers{"experiment", "data"};
    for (const ReportColumn& c : kTable1Md) md_headers.emplace_back(c.column().header);
    md_headers.emplace_back("config");
    std::ostringstream md;
    md << header("Table I reproduced", info)
       << "Inliers and outliers at sigma are the paper's definition; at 2 sigma (one beam "
          "spacing) they are what a reconstruction denser than the data can reach (DESIGN.md, "
          "Metrics). The paper's row is under ours where the paper has one.\n\n"
       << md_header(md_headers);

    std::vector<std::string> csv_headers{"name", "section", "status", "input"};
    for (const ReportColumn& c : kTable1Csv) csv_headers.emplace_back(c.name());
    csv_headers.insert(csv_headers.end(), {"quick", "config", "paper_data_set"});
    for (const ReportColumn& c : kTable1PaperCsv)
        csv_headers.push_back("paper_" + std::string(c.name()));
    std::ostringstream csv;
    csv << csv_row(csv_headers);

    for (const ReproduceRow& r : rows) {
        const PlanEntry& e = r.entry;
        const std::string cfg = config_label(e, info.quick, global_quick);
        const PaperRow* paper = paper_row(e.paper);
        std::vector<std::string> fields{e.name, e.section, "", e.input};
        if (r.skipped) {
            md << md_row(padded({e.name, md_cell(e.input), "skipped: " + md_cell(r.note)},
                                md_headers.size()));
            fields[2] = "skipped";
            fields.resize(fields.size() + std::size(kTable1Csv));
            fields.insert(fields.end(), {info.quick ? "1" : "0", cfg});
            csv << csv_row(padded(fields, csv_headers.size()));
            continue;
        }
        const RunNumbers n = RunNumbers::of_file(r.result.file);
        const MetricColumn& points = metric_column("data_points");
        std::vector<std::string> cells{
            e.name, md_cell(e.input) + " (" +
                        (r.max_scans > 0 ? fmt::format("first {} scans, ", r.max_scans) : "") +
                        md_text(points, points.value(n)) + " pts)"};
        for (const ReportColumn& c : kTable1Md)
            cells.push_back(md_text(c.column(), c.column().value(n)));
        cells.back() += r.result.reused ? " (earlier run)" : "";  // the runtime
        cells.push_back(md_cell(cfg));
        md << md_row(cells);
        if (paper != nullptr) {
            std::vector<std::string> paper_cells{"*paper: " + std::string(paper->data_set) + "*",
                                                 ""};
            for (const ReportColumn& c : kTable1Md) {
                const auto v = paper_value(*paper, c.key);
                paper_cells.push_back(v ? md_text(c.column(), *v) : "");
            }
            md << md_row(padded(paper_cells, md_headers.size()));
        }
        // Shortest round-trip formatting: the CSV holds exactly the model file's numbers.
        fields[2] = r.result.reused ? "reused" : "done";
        for (const ReportColumn& c : kTable1Csv) fields.push_back(csv_text(c.column().value(n)));
        fields.insert(fields.end(), {info.quick ? "1" : "0", cfg});
        if (paper != nullptr) {
            fields.emplace_back(paper->data_set);
            for (const ReportColumn& c : kTable1PaperCsv)
                fields.push_back(csv_text(*paper_value(*paper, c.key)));
        }
        csv << csv_row(padded(fields, csv_headers.size()));
    }
    io::write_file_atomic((out / "table1.md").string(), md.str());
    io::write_file_atomic((out / "table1.csv").string(), csv.str());
}

void write_rebuild(const std::filesystem::path& out,
                   const std::vector<ReproduceRow>& rows,
                   const RunInfo& info) {
    std::vector<std::string> headers{"experiment", "alphabet from"};
    for (const ReportColumn& c : kRebuildMd) headers.emplace_back(c.column().header);
    std::ostringstream md;
    md << header("Scene rebuilding reproduced", info)
       << "A second scene encoded with the alphabet learned on the first (paper IV-B: model "
          "construction and instance reduction with a fixed alphabet).\n\n"
       << md_header(headers);
    for (const ReproduceRow& r : rows) {
        if (r.entry.alphabet_from.empty()) continue;
        if (r.skipped) {
            md << md_row(
                padded({r.entry.name, r.entry.alphabet_from, "skipped: " + md_cell(r.note)},
                       headers.size()));
            continue;
        }
        const RunNumbers n = RunNumbers::of_file(r.result.file);
        std::vector<std::string> cells{r.entry.name, r.entry.alphabet_from};
        for (const ReportColumn& c : kRebuildMd)
            cells.push_back(md_text(c.column(), c.column().value(n)));
        md << md_row(cells);
        if (r.entry.paper == "rebuild") {
            std::vector<std::string> paper_cells{"*paper: second corridor scene*", "single scene"};
            for (const ReportColumn& c : kRebuildMd) {
                const auto v = paper_value(kPaperRebuild, c.key);
                paper_cells.push_back(v ? md_text(c.column(), *v) : "");
            }
            md << md_row(paper_cells);
        }
    }
    io::write_file_atomic((out / "rebuild.md").string(), md.str());
}

// BIC against |A| and instances per word, by scripts/plot_model.py (matplotlib, h5py).
bool write_plots(const std::filesystem::path& out, const ReproduceRow& r) {
    return run_python_script("plot_model.py",
                             {experiment_files(out, r.entry.name).model.string(), "--out",
                              (out / "plots").string(), "--label", r.entry.name});
}

}  // namespace

Plan load_plan(const std::filesystem::path& path) {
    const YAML::Node root = load_yaml_file(path, "plan");
    Plan plan;
    plan.path = path;
    const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
    try {
        check_known_keys(root, {"real_data", "quick", "experiments"}, path, "top level");
        plan.real_data = dir / root["real_data"].as<std::string>("../../shared/data/real");
        plan.quick = parse_quick(root["quick"], path, "quick");
        if (!root["experiments"] || !root["experiments"].IsSequence() ||
            root["experiments"].size() == 0)
            plan_error(path, "experiments", "expected a non-empty list");
        std::set<std::string> names;
        for (const YAML::Node& n : root["experiments"]) {
            PlanEntry e;
            const std::string where =
                "experiment " + (n["name"] ? n["name"].as<std::string>() : std::string("?"));
            check_known_keys(n,
                             {"name", "section", "input", "config", "set", "paper", "alphabet_from",
                              "max_scans", "z_range", "quick"},
                             path, where);
            if (!n["name"] || !n["input"]) plan_error(path, where, "needs name and input");
            e.name = n["name"].as<std::string>();
            e.section = n["section"].as<std::string>("");
            e.input = n["input"].as<std::string>();
            if (n["config"]) e.config = (dir / n["config"].as<std::string>()).string();
            if (n["set"]) e.overrides = n["set"].as<std::vector<std::string>>();
            e.paper = n["paper"].as<std::string>("");
            e.alphabet_from = n["alphabet_from"].as<std::string>("");
            e.max_scans = n["max_scans"].as<std::size_t>(0);
            if (n["z_range"]) e.z_range = n["z_range"].as<std::vector<double>>();
            e.quick = parse_quick(n["quick"], path, where + ": quick");
            if (!names.insert(e.name).second) plan_error(path, where, "name used twice");
            if (!e.alphabet_from.empty() && !names.contains(e.alphabet_from))
                plan_error(path, where,
                           "alphabet_from '" + e.alphabet_from + "' names no earlier experiment");
            if (!e.paper.empty() && e.paper != "rebuild" && paper_row(e.paper) == nullptr)
                plan_error(
                    path, where,
                    "paper '" + e.paper + "': use single_scene, corridor, outdoor or rebuild");
            if (!e.z_range.empty() && (e.z_range.size() != 2 || !(e.z_range[1] > e.z_range[0])))
                plan_error(path, where, "z_range needs [min, max] with min < max");
            if (!e.config.empty() && !std::filesystem::exists(e.config))
                plan_error(path, where, "config " + e.config + " does not exist");
            plan.entries.push_back(std::move(e));
        }
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(path.string() + ": " + e.what());
    }
    return plan;
}

std::vector<ReproduceRow> reproduce(const Plan& plan, const ReproduceOptions& options) {
    check_output_folder(options.out);
    const std::filesystem::path real_data =
        options.real_data.empty() ? plan.real_data : options.real_data;
    const auto start = std::chrono::steady_clock::now();
    // What the run is made from, taken now: the checkout may move on while it runs.
    RunInfo info;
    info.when = now_utc();
    info.commit = source_commit();
    std::vector<ReproduceRow> rows;
    std::map<std::string, std::filesystem::path> models;  // experiment → its model file
    const std::size_t total = plan.entries.size();
    for (const PlanEntry& entry : plan.entries) {
        ReproduceRow row;
        row.entry = entry;
        const std::string source =
            resolve_input_source(entry.input, plan.path.parent_path(), real_data);
        if (entry.input.starts_with("real:") && !std::filesystem::exists(source)) {
            row.skipped = true;
            row.note = "real data not found at " + source;
        } else if (!entry.alphabet_from.empty() && !models.contains(entry.alphabet_from)) {
            row.skipped = true;
            row.note = "its alphabet's experiment " + entry.alphabet_from + " was skipped";
        }
        if (row.skipped) {
            spdlog::warn("{}: skipped, {}", entry.name, row.note);
            rows.push_back(std::move(row));
            continue;
        }
        ConfigOptions config;
        if (!entry.config.empty()) config.config_paths = {entry.config};
        config.overrides = entry.overrides;
        Experiment e;
        e.name = entry.name;
        e.files = experiment_files(options.out, entry.name);
        e.reuse_finished = true;
        e.resume = ResumePolicy::kAuto;
        e.show_progress = options.show_progress;
        e.input.source = source;
        e.input.max_scans = entry.max_scans;
        if (options.quick) {
            for (const auto& o : plan.quick.overrides) config.overrides.push_back(o);
            for (const auto& o : entry.quick.overrides) config.overrides.push_back(o);
            if (entry.quick.max_scans > 0) e.input.max_scans = entry.quick.max_scans;
        }
        e.config = config.resolve();
        row.max_scans = e.input.max_scans;
        if (!entry.alphabet_from.empty())
            e.alphabet_model = models.at(entry.alphabet_from).string();
        if (entry.z_range.size() == 2) {
            e.picture.min_z_m = entry.z_range[0];
            e.picture.max_z_m = entry.z_range[1];
        }
        spdlog::info("reproduce: experiment {}/{}: {} ({})", rows.size() + 1, total, entry.name,
                     entry.section);
        row.result = run_experiment(e, options.out / "data");
        models[entry.name] = e.files.model;
        if (options.plots) write_plots(options.out, row);
        if (options.pages) write_experiment_view(e, row.result, options.out / "data");
        rows.push_back(std::move(row));
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        spdlog::info("reproduce: {}/{} experiments done, {} elapsed", rows.size(), total,
                     Progress::format_duration(elapsed));
    }

    info.machine = machine_description();
    info.plan = plan.path.filename().string();
    info.threads = tbb::this_task_arena::max_concurrency();
    info.quick = options.quick;
    info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const auto& o : plan.quick.overrides)
        info.quick_settings += (info.quick_settings.empty() ? "" : ", ") + o;
    write_table1(options.out, rows, info, plan.quick);
    write_rebuild(options.out, rows, info);
    write_reproduce_index(options.out, rows);
    spdlog::info("reproduce: wrote {}/table1.md, table1.csv, rebuild.md in {}",
                 options.out.string(), Progress::format_duration(info.wall_s));
    return rows;
}

void register_reproduce_command(CLI::App& app, const GlobalOptions& global, Action& action) {
    struct Options {
        std::string plan;
        std::string out;
        std::string real_data;
        bool quick = false;
        bool no_plots = false;
        bool no_pages = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "reproduce",
        "the paper's Table I, scene rebuilding and figures: every experiment of a plan file, "
        "then table1.md/.csv, rebuild.md, plots and pictures");
    cmd->add_option("--plan", o->plan,
                    "plan file (default: configs/reproduce.yaml of the source tree)");
    cmd->add_option("--out,-o", o->out,
                    "output folder (default results/paper, or results/paper_quick with --quick)");
    cmd->add_flag("--quick", o->quick,
                  "reduced budgets (the plan's quick settings), minutes not hours");
    cmd->add_option("--real-data", o->real_data,
                    "folder of the real scans (default: the plan's real_data)");
    cmd->add_flag("--no-plots", o->no_plots, "skip the matplotlib plots");
    cmd->add_flag("--no-pages", o->no_pages, "skip the interactive pages (NAME_view.html)");
    cmd->callback([o, &global, &action] {
        action = [o, &global] {
            const std::filesystem::path plan_path =
                o->plan.empty() ? source_tree() / "configs" / "reproduce.yaml"
                                : std::filesystem::path(o->plan);
            if (!std::filesystem::exists(plan_path))
                throw UsageError("plan " + plan_path.string() + " does not exist");
            const Plan plan = load_plan(plan_path);
            ReproduceOptions options;
            options.out =
                o->out.empty() ? (o->quick ? "results/paper_quick" : "results/paper") : o->out;
            options.quick = o->quick;
            options.show_progress = !global.quiet;
            options.plots = !o->no_plots;
            options.pages = !o->no_pages;
            options.real_data = o->real_data;
            reproduce(plan, options);
            return 0;
        };
    });
}

}  // namespace recur3d::pipeline
