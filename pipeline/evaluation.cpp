// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/evaluation.hpp"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>

#include "pipeline/metric_columns.hpp"
#include "stages/data_cloud.hpp"
#include "stages/knn.hpp"

namespace recur3d::pipeline {

PipelineConfig model_config(const io::ModelFile& model, const std::string& path) {
    // A model file from elsewhere is as untrusted as a config file: the same checks apply.
    const std::string origin = path + " (config attribute)";
    PipelineConfig config = parse_config(model.config_yaml, origin);
    validate(config, origin);
    return config;
}

Evaluation evaluate_model(const io::ModelFile& model,
                          const Dataset& data,
                          const PipelineConfig& config) {
    const auto t0 = std::chrono::steady_clock::now();
    Evaluation e;
    const DataCloud cloud(data);
    const std::vector<double> sigmas = compute_sigmas(data, config.likelihood);
    e.reconstruction = reconstruct(model.alphabet, model.model, model.epsilon_m);
    e.metrics = compute_metrics(cloud, sigmas, model.alphabet, model.model, e.reconstruction,
                                config.metrics);
    std::size_t word_points = 0;
    for (const Word& w : model.alphabet.words) word_points += w.points.size();
    e.bic = evaluate_bic(cloud.points(), sigmas, e.reconstruction.points, word_points,
                         model.model.instances.size(), config.likelihood);
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return e;
}

std::uint32_t most_frequent_word(const Alphabet& alphabet, const Model& model) {
    const std::vector<WordShare> shares = word_shares(alphabet, model);
    return shares.empty() ? kNoWord : shares.front().word;
}

ColouredCloud colour_reconstruction(const io::ModelFile& model,
                                    const Reconstruction& r,
                                    const PointCloud* uncovered,
                                    ColourScheme scheme) {
    ColouredCloud out;
    out.points = r.points;
    Colouring c = colour_words(model.alphabet, model.model, r.points, r.word, scheme,
                               uncovered != nullptr ? uncovered->size() : 0);
    out.rgb = std::move(c.rgb);
    out.legend = std::move(c.legend);
    if (uncovered != nullptr) {
        out.points.insert(out.points.end(), uncovered->begin(), uncovered->end());
        out.rgb.insert(out.rgb.end(), uncovered->size(), kUncoveredColour);
    }
    return out;
}

PointCloud uncovered_points(const PointCloud& data,
                            std::span<const double> sigmas,
                            const PointCloud& reconstruction,
                            double sigma_factor) {
    std::vector<std::uint8_t> covered(data.size(), 0);
    if (!reconstruction.empty()) {
        const KdTree tree(reconstruction);
        tbb::parallel_for(std::size_t{0}, data.size(), [&](std::size_t i) {
            Neighbor n;
            if (tree.nearest(data[i], n) && static_cast<double>(n.squared_dist) <=
                                                sigma_factor * sigma_factor * sigmas[i] * sigmas[i])
                covered[i] = 1;
        });
    }
    PointCloud out;
    for (std::size_t i = 0; i < data.size(); ++i)
        if (!covered[i]) out.push_back(data[i]);
    return out;
}

std::string metrics_json(const io::ModelFile& model, const Evaluation& e) {
    // Every metric column but those that describe the run rather than the model against this
    // data (its rounds and command), then the model's timings and this evaluation's time.
    const RunNumbers n{model, e.metrics, e.bic.bic, e.bic.log_likelihood, e.bic.k};
    std::string o = "{";
    for (const MetricColumn& c : kMetricColumns) {
        if (c.key == "rounds" || c.key == "command") continue;
        if (o.size() > 1) o += ", ";
        o += '"';
        o += c.key;
        o += "\": " + json_text(c.value(n));
    }
    o += ", \"timings_s\": {";
    bool first = true;
    for (const auto& [stage, s] : model.timings_s) {
        if (!first) o += ", ";
        o += '"' + stage + "\": " + json_text(s);
        first = false;
    }
    return o + "}, \"evaluate_s\": " + json_text(e.seconds) + "}\n";
}

std::string metrics_text(const io::ModelFile& model, const Evaluation& e) {
    const Metrics& m = e.metrics;
    char buf[2048];
    std::snprintf(buf, sizeof buf,
                  "alphabet size |A|     %zu words (%zu points)\n"
                  "instances |M|         %zu\n"
                  "word radius delta     %.3f m, epsilon %.4f m\n"
                  "data points N         %zu (%zu after epsilon sparsification)\n"
                  "reconstruction |R^|   %zu points\n"
                  "compression rate      %.1f %%  (%llu / %llu bytes)\n"
                  "gzip rate             %.1f %%\n"
                  "inliers / outliers    %.1f %% / %.1f %%  at sigma (the paper's definition)\n"
                  "                      %.1f %% / %.1f %%  at 2 sigma (one beam spacing)\n"
                  "ceiling (data sparsified with epsilon): %.1f %% at sigma, %.1f %% at 2 sigma\n"
                  "BIC                   %.6g  (ln L %.6g, k %zu)\n"
                  "run time              %.1f s\n",
                  m.alphabet_size, m.word_points, m.instances, model.alphabet.delta_m,
                  model.epsilon_m, m.data_points, m.sparse_data_points, m.reconstruction_points,
                  100.0 * m.compression_rate, static_cast<unsigned long long>(m.model_bytes),
                  static_cast<unsigned long long>(m.original_bytes), 100.0 * m.gzip_rate,
                  100.0 * m.at_sigma.inlier_rate, 100.0 * m.at_sigma.outlier_rate,
                  100.0 * m.at_2sigma.inlier_rate, 100.0 * m.at_2sigma.outlier_rate,
                  100.0 * m.ceiling_inlier_rate, 100.0 * m.ceiling_inlier_rate_2sigma, e.bic.bic,
                  e.bic.log_likelihood, e.bic.k, model_runtime_s(model));
    return buf;
}

}  // namespace recur3d::pipeline
