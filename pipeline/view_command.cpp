// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `view`, and the pages and index of `reproduce`.
#include "pipeline/view_command.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <memory>
#include <sstream>

#include "io/dataset_reader.hpp"
#include "io/reader_util.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/compact.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/metric_columns.hpp"
#include "pipeline/paths.hpp"
#include "pipeline/report.hpp"
#include "stages/data_cloud.hpp"
#include "stages/knn.hpp"
#include "stages/likelihood.hpp"
#include "stages/metrics.hpp"
#include "stages/reconstruction.hpp"
#include "web/viewer_template.hpp"

namespace recur3d::pipeline {
namespace {

constexpr double kUncoveredSigmas = 2.0;  // one beam spacing, as `reconstruct --input`

// The original scans, coloured by height (ids: the scan of each point, for colour by scan).
ViewLayer original_layer(const Dataset& data) {
    ViewLayer l;
    l.key = "original";
    l.label = data.scans.size() == 1 ? "original scan" : "original scans";
    if (data.scans.size() > 1) l.note = std::to_string(data.scans.size()) + " scans";
    l.colouring = ViewColouring::kHeight;
    l.visible = false;
    l.points.reserve(data.total_points());
    const bool ids = data.scans.size() <= kViewNoWord;
    for (std::size_t s = 0; s < data.scans.size(); ++s) {
        const PointCloud& pts = data.scans[s].points;
        l.points.insert(l.points.end(), pts.begin(), pts.end());
        if (ids) l.ids.insert(l.ids.end(), pts.size(), static_cast<std::uint16_t>(s));
    }
    return l;
}

ViewLayer uncovered_layer(PointCloud points) {
    ViewLayer l;
    l.key = "uncovered";
    l.label = "uncovered data points";
    l.note = "no reconstructed point within 2 sigma (one beam spacing)";
    l.colour = kViewUncovered;
    l.points = std::move(points);
    return l;
}

std::vector<std::pair<std::string, std::size_t>> scan_list(const Dataset& data) {
    std::vector<std::pair<std::string, std::size_t>> out;
    for (const Scan& s : data.scans) out.emplace_back(s.name, s.points.size());
    return out;
}

std::uint16_t word_id16(std::uint32_t w) {
    if (w >= kViewNoWord)
        throw std::runtime_error("word id " + std::to_string(w) +
                                 ": the page holds word ids below 65535 only");
    return static_cast<std::uint16_t>(w);
}

// The gallery: every word with an instance, and the instances.
void add_words(ViewPage& page,
               const std::vector<PointCloud>& word_points,
               const std::vector<ViewInstance>& instances,
               double delta_m) {
    std::vector<std::size_t> uses(word_points.size(), 0);
    for (const ViewInstance& inst : instances)
        if (inst.word < uses.size()) ++uses[inst.word];
    for (std::uint32_t w = 0; w < word_points.size(); ++w)
        if (uses[w] > 0) page.words.push_back({word_id16(w), uses[w], word_points[w]});
    page.instances = instances;
    page.delta_m = delta_m;
}

// The metrics of a model as the reports show them (kMetricColumns, Markdown formatting).
std::vector<std::pair<std::string, std::string>> metric_rows(const RunNumbers& n) {
    std::vector<std::pair<std::string, std::string>> rows;
    for (const MetricColumn& c : kMetricColumns) {
        std::string label(c.header);
        label.erase(std::remove(label.begin(), label.end(), '\\'), label.end());
        rows.emplace_back(label, md_text(c, c.value(n)));
    }
    return rows;
}

Dataset read_input(const std::string& path, const PipelineConfig& config) {
    Dataset data = io::read_dataset(path, config.input);
    spdlog::info("read {}: {} scans, {} points", path, data.scans.size(), data.total_points());
    return data;
}

bool is_r3d(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open");
    std::array<char, 4> magic{};
    in.read(magic.data(), magic.size());
    return in.gcount() == 4 &&
           std::equal(magic.begin(), magic.end(), io::kR3dMagic.begin(),
                      [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; });
}

// The config of a compact file: its CONF section holds one `section.key: value` line per key
// that differed from the writer's defaults (compress.cpp, compact_config_text), read here as
// --set overrides over the defaults.
PipelineConfig compact_file_config(const std::string& text, const std::string& path) {
    PipelineConfig config;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const std::size_t colon = line.find(": ");
        if (colon == std::string::npos || colon == 0)
            throw std::runtime_error(path + ": CONF section: expected 'section.key: value', got '" +
                                     line + "'");
        try {
            apply_override(config, line.substr(0, colon) + "=" + line.substr(colon + 2));
        } catch (const std::exception& e) {
            throw std::runtime_error(path + ": CONF section: " + e.what());
        }
    }
    return config;
}

struct ViewOptions {
    ConfigOptions config;  // the input section reads --input (default: the file's own config)
    std::string model;
    std::string input;
    std::string out;
    std::string alphabet;
    std::string title;
};

int run_view(const ViewOptions& o) {
    check_output_path(o.out);
    if (!view_template_available())
        throw std::runtime_error(
            "this recur3d was built without the page template of `view` (no node or "
            "web/node_modules at build time): run scripts/setup.sh, or `npm ci --prefix web` "
            "and build again");
    const bool given_config = !o.config.config_paths.empty() || !o.config.overrides.empty();
    ViewPage page;
    if (is_r3d(o.model)) {
        const io::R3dFile file = io::read_r3d(o.model);
        std::unique_ptr<codec::DecodedAlphabet> linked;
        if (!file.alphabet.link.empty()) {
            const std::string path =
                !o.alphabet.empty()
                    ? o.alphabet
                    : (std::filesystem::path(o.model).parent_path() / file.alphabet.link).string();
            const io::R3dAlphabet a = io::read_r3a(path);
            if (a.hash != file.alphabet.hash)
                throw std::runtime_error(path + ": not the alphabet " + o.model +
                                         " was made with (content hash differs)");
            linked =
                std::make_unique<codec::DecodedAlphabet>(codec::decode_alphabet(a.bytes, a.words));
        }
        PipelineConfig config = compact_file_config(file.config_yaml, o.model);
        if (given_config) config.input = o.config.resolve().input;
        std::unique_ptr<Dataset> data;
        if (!o.input.empty()) data = std::make_unique<Dataset>(read_input(o.input, config));
        page = r3d_view_page(file, linked.get(), o.model, std::filesystem::file_size(o.model),
                             data.get(), o.input, config);
    } else {
        const io::ModelFile model = io::read_model_file(o.model);
        PipelineConfig config = model_config(model, o.model);
        if (given_config) config.input = o.config.resolve().input;
        std::string input = o.input;
        if (input.empty() && !model.input_path.empty() &&
            std::filesystem::exists(model.input_path)) {
            input = model.input_path;
            spdlog::info("{}: no --input, showing the data set it was made from, {}", o.model,
                         input);
        }
        std::unique_ptr<Dataset> data;
        if (!input.empty()) {
            data = std::make_unique<Dataset>(read_input(input, config));
            if (io::dataset_hash(*data) != model.input_hash) {
                // reproduce may learn from the first scans of a data set only (max_scans,
                // not in the model file): the prefix of scans the model was made from.
                bool found = false;
                for (std::size_t k = data->scans.size(); k-- > 1 && !found;) {
                    Dataset prefix{data->name,
                                   {data->scans.begin(),
                                    data->scans.begin() + static_cast<std::ptrdiff_t>(k)}};
                    if (io::dataset_hash(prefix) == model.input_hash) {
                        spdlog::info("{}: the model was made from its first {} of {} scans", input,
                                     k, data->scans.size());
                        *data = std::move(prefix);
                        found = true;
                    }
                }
                if (!found)
                    spdlog::warn(
                        "{}: the data read differ from those the model was made from (content "
                        "hash; other input settings?); the instances were placed for those",
                        input);
            }
        } else {
            spdlog::warn("{}: no --input: the page shows the reconstruction only", o.model);
        }
        page = model_view_page(model, o.model, data.get(), input, config);
    }
    if (!o.title.empty()) page.title = o.title;
    write_view_page(o.out, page);
    return 0;
}

}  // namespace

ViewPage model_view_page(const io::ModelFile& model,
                         const std::string& model_label,
                         const Dataset* data,
                         const std::string& data_label,
                         const PipelineConfig& config) {
    ViewPage page;
    const std::string name = !model.input_name.empty()
                                 ? model.input_name
                                 : std::filesystem::path(model_label).stem().string();
    page.title = name + " — recur3d " + (model.command.empty() ? "model" : model.command);
    page.subtitle = "model: " + model_label + (data ? "\ninput: " + data_label : "");
    const Reconstruction r = reconstruct(model.alphabet, model.model, model.epsilon_m);
    const std::uint32_t most = most_frequent_word(model.alphabet, model.model);
    page.most_frequent_word = most == kNoWord ? kViewNoWord : word_id16(most);

    if (data != nullptr) page.layers.push_back(original_layer(*data));
    ViewLayer recon;
    recon.key = "reconstruction";
    recon.label = "reconstruction";
    recon.note = "one point per epsilon-voxel; most frequent word yellow, other words blue";
    recon.colouring = ViewColouring::kWord;
    recon.points = r.points;
    recon.ids.reserve(r.word.size());
    for (const std::uint32_t w : r.word) recon.ids.push_back(word_id16(w));
    page.layers.push_back(std::move(recon));

    std::vector<PointCloud> word_points;
    for (const Word& w : model.alphabet.words) word_points.push_back(w.points);
    std::vector<ViewInstance> instances;
    for (const Instance& i : model.model.instances) instances.push_back({i.word, i.T_world_word});
    add_words(page, word_points, instances, model.alphabet.delta_m);
    page.history = model.history;

    if (data != nullptr) {
        const DataCloud cloud(*data);
        const std::vector<double> sigmas = compute_sigmas(*data, config.likelihood);
        page.layers.push_back(
            uncovered_layer(uncovered_points(cloud.points(), sigmas, r.points, kUncoveredSigmas)));
        page.scans = scan_list(*data);
    }
    if (model.has_metrics) {
        page.metrics = metric_rows(RunNumbers::of_file(model));
    } else if (data != nullptr) {
        const Evaluation e = evaluate_model(model, *data, config);
        page.metrics =
            metric_rows(RunNumbers{model, e.metrics, e.bic.bic, e.bic.log_likelihood, e.bic.k});
    } else {
        page.metrics = {{"|A|", std::to_string(model.alphabet.words.size())},
                        {"|M|", thousands(model.model.instances.size())},
                        {"|R^|", thousands(r.points.size())}};
    }
    return page;
}

ViewPage r3d_view_page(const io::R3dFile& file,
                       const codec::DecodedAlphabet* linked,
                       const std::string& file_label,
                       std::uint64_t file_bytes,
                       const Dataset* data,
                       const std::string& data_label,
                       const PipelineConfig& config) {
    ViewPage page;
    page.title = std::filesystem::path(file_label).filename().string() + " — recur3d compact file";
    page.subtitle = "compact file: " + file_label + (data ? "\ninput: " + data_label : "");
    const Dataset decoded = decompress(file, linked);
    PointCloud points;
    for (const Scan& s : decoded.scans)
        points.insert(points.end(), s.points.begin(), s.points.end());

    // Which decoded points are instance points, and of which word: the decoded instances
    // placed again (Eq. 2, every word point), each decoded point labelled with the word of the
    // placement it coincides with (within 0.1 mm; the rest were coded directly).
    const codec::DecodedAlphabet alphabet = file_alphabet(file, linked);
    std::vector<ViewInstance> instances;
    for (std::size_t s = 0; s < file.scans.size(); ++s) {
        const auto& fi = file.instances[s];
        if (fi.count == 0 || alphabet.words.empty()) continue;
        const io::R3dScan& sc = file.scans[s];
        for (const codec::DecodedInstance& d : codec::decode_instances(
                 fi.bytes, fi.count, static_cast<std::uint32_t>(alphabet.words.size()),
                 alphabet.delta_m, {sc.T_world_sensor, sc.alpha_rad, sc.sigma_factor},
                 file.quantization))
            instances.push_back({d.word, d.T_world_word});
    }
    ViewLayer layer;
    layer.key = "reconstruction";
    layer.label = "decoded points";
    layer.points = std::move(points);
    if (instances.empty()) {
        layer.colouring = ViewColouring::kConstant;
        layer.colour = kViewDirect;
        layer.note = "the file has no word instances: every point was coded directly";
    } else {
        PointCloud placed;
        std::vector<std::uint16_t> placed_word;
        for (const ViewInstance& inst : instances)
            for (const Point3f& p : alphabet.words[inst.word]) {
                placed.push_back(place(inst.T_world_word, p));
                placed_word.push_back(word_id16(inst.word));
            }
        const KdTree tree(placed);
        layer.ids.assign(layer.points.size(), kViewNoWord);
        tbb::parallel_for(std::size_t{0}, layer.points.size(), [&](std::size_t i) {
            Neighbor n;
            if (tree.nearest(layer.points[i], n) && n.squared_dist <= 1e-8F)
                layer.ids[i] = placed_word[n.index];
        });
        layer.colouring = ViewColouring::kWord;
        layer.note =
            "instance points: most frequent word yellow, others blue; coded directly: green";
    }
    std::vector<PointCloud> word_points(alphabet.words.begin(), alphabet.words.end());
    add_words(page, word_points, instances, alphabet.delta_m);
    std::vector<std::size_t> uses(alphabet.words.size(), 0);
    for (const ViewInstance& inst : instances) ++uses[inst.word];
    std::uint32_t most = kViewNoWord;
    for (std::uint32_t w = 0; w < uses.size(); ++w)
        if (uses[w] > 0 && (most == kViewNoWord || uses[w] > uses[most])) most = w;
    page.most_frequent_word = most;

    const std::size_t n_decoded = layer.points.size();
    page.metrics = {{"file size", thousands(file_bytes) + " bytes"},
                    {"scans", std::to_string(file.scans.size())},
                    {"decoded points", thousands(n_decoded)},
                    {"words", std::to_string(alphabet.words.size())},
                    {"instances", thousands(instances.size())}};
    if (data != nullptr) {
        page.layers.push_back(original_layer(*data));
        const DataCloud cloud(*data);
        const std::vector<double> sigmas = compute_sigmas(*data, config.likelihood);
        const CoverageAt c1 = coverage(cloud.points(), sigmas, layer.points, 1.0);
        const CoverageAt c2 = coverage(cloud.points(), sigmas, layer.points, kUncoveredSigmas);
        const double n = static_cast<double>(cloud.size());
        page.metrics.insert(
            page.metrics.end(),
            {{"original points", thousands(cloud.size())},
             {"rate (of 12 B a point)", percent(static_cast<double>(file_bytes) / (12.0 * n))},
             {"bits per point", fmt::format("{:.3f}", 8.0 * static_cast<double>(file_bytes) / n)},
             {"inliers (sigma)", percent(c1.inlier_rate)},
             {"outliers (sigma)", percent(c1.outlier_rate)},
             {"inliers (2 sigma)", percent(c2.inlier_rate)},
             {"outliers (2 sigma)", percent(c2.outlier_rate)}});
        PointCloud uncovered =
            uncovered_points(cloud.points(), sigmas, layer.points, kUncoveredSigmas);
        page.layers.push_back(std::move(layer));
        page.layers.push_back(uncovered_layer(std::move(uncovered)));
        page.scans = scan_list(*data);
    } else {
        page.metrics.emplace_back(
            "bits per decoded point",
            fmt::format("{:.3f}", 8.0 * static_cast<double>(file_bytes) /
                                      static_cast<double>(std::max<std::size_t>(n_decoded, 1))));
        page.layers.push_back(std::move(layer));
        page.scans = scan_list(decoded);
    }
    return page;
}

bool view_template_available() { return !web::viewer_template().empty(); }

void write_view_page(const std::string& path, const ViewPage& page) {
    if (!view_template_available())
        throw std::runtime_error(path +
                                 ": this recur3d was built without the page template of `view` "
                                 "(no node at build time; run scripts/setup.sh)");
    const std::string html = render_view_page(page, web::viewer_template());
    io::write_file_atomic(path, html);
    std::size_t points = 0;
    for (const ViewLayer& l : page.layers) points += l.points.size();
    spdlog::info("wrote {} ({:.1f} MB, {} points in {} layers, {} words)", path,
                 static_cast<double>(html.size()) / 1e6, points, page.layers.size(),
                 page.words.size());
}

std::filesystem::path write_experiment_view(const Experiment& e,
                                            const ExperimentResult& result,
                                            const std::filesystem::path& cache_dir) {
    if (!view_template_available()) {
        spdlog::warn("{}: no page (this recur3d was built without the page template of view)",
                     e.name);
        return {};
    }
    const std::filesystem::path path = e.files.model.parent_path() / (e.name + "_view.html");
    const Dataset data = load_experiment_input(e.input, e.config, cache_dir, nullptr);
    ViewPage page = model_view_page(result.file, e.files.model.filename().string(), &data,
                                    result.data_path, model_config(result.file, e.files.model));
    page.title = e.name + " — recur3d reproduce";
    if (e.picture.max_z_m > e.picture.min_z_m) page.clip_z_m = e.picture.max_z_m;
    write_view_page(path.string(), page);
    return path;
}

void write_reproduce_index(const std::filesystem::path& out,
                           const std::vector<ReproduceRow>& rows) {
    namespace fs = std::filesystem;
    const auto link = [&out](const fs::path& file, const std::string& text) -> std::string {
        if (!fs::exists(out / file)) return "";
        return "<a href=\"" + html_text(file.generic_string()) + "\">" + html_text(text) + "</a> ";
    };
    constexpr std::string_view kColumns[] = {"alphabet_size", "instances", "compression_rate",
                                             "inliers",       "outliers",  "inliers_2sigma",
                                             "runtime_s"};
    std::ostringstream h;
    h << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
         "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
         "style-src 'unsafe-inline'; img-src 'self'\">\n"
         "<title>recur3d reproduce</title>\n<style>body{font:14px/1.4 system-ui,sans-serif;"
         "margin:20px;color:#222}table{border-collapse:collapse}td,th{padding:3px 8px;"
         "border-bottom:1px solid #ddd;text-align:left}td.n{text-align:right}"
         "img{width:160px;border:1px solid #ccc;display:block}</style></head><body>\n"
         "<h1>recur3d reproduce</h1>\n<p>Tables: "
      << link("table1.md", "table1.md") << link("table1.csv", "table1.csv")
      << link("rebuild.md", "rebuild.md")
      << "</p>\n<p>Each experiment's page (view.html) is an interactive 3D view of its "
         "reconstruction against the data; it works offline.</p>\n<table>\n<tr><th>experiment"
         "</th><th>section</th>";
    for (const std::string_view key : kColumns) {
        std::string header(metric_column(key).header);
        header.erase(std::remove(header.begin(), header.end(), '\\'), header.end());
        h << "<th>" << html_text(header) << "</th>";
    }
    h << "<th>files</th><th>reconstruction</th></tr>\n";
    for (const ReproduceRow& r : rows) {
        const std::string& name = r.entry.name;
        h << "<tr><td>" << html_text(name) << "</td><td>" << html_text(r.entry.section) << "</td>";
        if (r.skipped) {
            h << "<td colspan=\"" << std::size(kColumns) + 2 << "\">skipped: " << html_text(r.note)
              << "</td></tr>\n";
            continue;
        }
        const RunNumbers n = RunNumbers::of_file(r.result.file);
        for (const std::string_view key : kColumns) {
            const MetricColumn& c = metric_column(key);
            h << "<td class=\"n\">" << html_text(md_text(c, c.value(n))) << "</td>";
        }
        h << "<td>" << link(name + "_view.html", "3D view") << link(name + "_recon.png", "recon")
          << link(name + "_original.png", "original") << link(name + "_words.png", "words")
          << link(fs::path("plots") / (name + "_bic.png"), "BIC")
          << link(fs::path("plots") / (name + "_instances.png"), "instances") << "</td><td>";
        if (fs::exists(out / (name + "_recon.png")))
            h << "<a href=\"" << html_text(name) << "_view.html\"><img src=\"" << html_text(name)
              << "_recon.png\" alt=\"" << html_text(name) << "\"></a>";
        h << "</td></tr>\n";
    }
    h << "</table>\n</body></html>\n";
    io::write_file_atomic((out / "index.html").string(), h.str());
    spdlog::info("reproduce: wrote {}", (out / "index.html").string());
}

void register_view_command(CLI::App& app, const GlobalOptions& /*global*/, Action& action) {
    auto o = std::make_shared<ViewOptions>();
    auto* view = app.add_subcommand(
        "view",
        "one self-contained HTML page (works offline) with an interactive 3D view of a model "
        "or compact file against its data, the word gallery, the BIC curve and the metrics");
    view->add_option("--model,-m", o->model, "model file (.h5) or compact file (.r3d)")
        ->required()
        ->check(CLI::ExistingFile);
    view->add_option("--input,-i", o->input,
                     "the original data (default for a model file: the data set it was made "
                     "from, if it still exists)");
    view->add_option("--out,-o", o->out, "HTML file to write")->required();
    view->add_option("--alphabet,-a", o->alphabet,
                     "the .r3a file of a compact file's linked alphabet (default: next to it)");
    view->add_option("--title", o->title, "page title (default: the data set's name)");
    o->config.add_to(*view);  // its input section reads --input (default: the file's config)
    view->callback([o, &action] { action = [o] { return run_view(*o); }; });
}

}  // namespace recur3d::pipeline
