// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/metrics.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <zlib.h>

#include <Eigen/Geometry>
#include <cstring>
#include <stdexcept>

#include "stages/knn.hpp"

namespace recur3d {
namespace {

void append_floats(std::vector<std::uint8_t>& out, const float* v, std::size_t n) {
    const std::size_t at = out.size();
    out.resize(at + n * sizeof(float));
    std::memcpy(out.data() + at, v, n * sizeof(float));
}

// Points of `from` whose nearest point in `to` lies within factor·σ (σ of the data point in the
// pair: `from_is_data` says which side carries the σ). Integer counts: the split does not matter.
std::size_t count_within(const PointCloud& from,
                         const PointCloud& to,
                         std::span<const double> sigmas,
                         bool from_is_data,
                         double factor) {
    if (from.empty() || to.empty()) return 0;
    const KdTree tree(to);
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, from.size(), 512), std::size_t{0},
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t acc) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                Neighbor nn;
                if (!tree.nearest(from[i], nn)) continue;
                const double s = factor * (from_is_data ? sigmas[i] : sigmas[nn.index]);
                const double d2 =
                    (from[i].cast<double>() - to[nn.index].cast<double>()).squaredNorm();
                if (d2 <= s * s) ++acc;
            }
            return acc;
        },
        [](std::size_t a, std::size_t b) { return a + b; });
}

}  // namespace

std::vector<std::uint8_t> model_binary(const Alphabet& alphabet, const Model& model) {
    std::vector<std::uint8_t> out;
    for (const Word& w : alphabet.words)
        for (const Point3f& p : w.points) append_floats(out, p.data(), 3);
    for (const Instance& inst : model.instances) {
        const std::size_t at = out.size();
        out.resize(at + sizeof(std::uint32_t));
        std::memcpy(out.data() + at, &inst.word, sizeof(std::uint32_t));
        const Eigen::AngleAxisd aa(inst.T_world_word.rotation());
        const Eigen::Vector3f t = inst.T_world_word.translation().cast<float>();
        const Eigen::Vector3f rv = (aa.angle() * aa.axis()).cast<float>();
        append_floats(out, t.data(), 3);
        append_floats(out, rv.data(), 3);
    }
    return out;
}

std::vector<std::uint8_t> cloud_binary(const PointCloud& cloud) {
    std::vector<std::uint8_t> out;
    out.reserve(cloud.size() * 12);
    for (const Point3f& p : cloud) append_floats(out, p.data(), 3);
    return out;
}

std::uint64_t zlib_size(const std::vector<std::uint8_t>& bytes, int level) {
    uLongf size = compressBound(static_cast<uLong>(bytes.size()));
    std::vector<Bytef> buffer(size);
    const int rc =
        compress2(buffer.data(), &size, bytes.data(), static_cast<uLong>(bytes.size()), level);
    if (rc != Z_OK)
        throw std::runtime_error("zlib compress2 failed with code " + std::to_string(rc));
    return size;
}

CoverageAt coverage(const PointCloud& data,
                    std::span<const double> sigmas,
                    const PointCloud& reconstruction,
                    double sigma_factor) {
    CoverageAt c;
    c.sigma_factor = sigma_factor;
    c.inliers = count_within(data, reconstruction, sigmas, true, sigma_factor);
    c.outliers =
        reconstruction.size() - count_within(reconstruction, data, sigmas, false, sigma_factor);
    if (!data.empty())
        c.inlier_rate = static_cast<double>(c.inliers) / static_cast<double>(data.size());
    if (!reconstruction.empty())
        c.outlier_rate =
            static_cast<double>(c.outliers) / static_cast<double>(reconstruction.size());
    return c;
}

Metrics compute_metrics(const DataCloud& cloud,
                        std::span<const double> sigmas,
                        const Alphabet& alphabet,
                        const Model& model,
                        const Reconstruction& reconstruction,
                        const MetricsConfig& config) {
    Metrics m;
    m.alphabet_size = alphabet.words.size();
    m.instances = model.instances.size();
    for (const Word& w : alphabet.words) m.word_points += w.points.size();
    m.data_points = cloud.size();
    m.reconstruction_points = reconstruction.points.size();
    const PointCloud sparse = sparsify(cloud.points(), reconstruction.epsilon_m);
    m.sparse_data_points = sparse.size();
    m.model_bytes = 12ULL * m.word_points + 28ULL * m.instances;  // 3 float + (6 float + 1 id)
    m.original_bytes = 12ULL * m.sparse_data_points;
    if (m.original_bytes > 0)
        m.compression_rate =
            static_cast<double>(m.model_bytes) / static_cast<double>(m.original_bytes);
    m.model_gzip_bytes = zlib_size(model_binary(alphabet, model), config.gzip_level);
    m.original_gzip_bytes = zlib_size(cloud_binary(sparse), config.gzip_level);
    if (m.original_gzip_bytes > 0)
        m.gzip_rate =
            static_cast<double>(m.model_gzip_bytes) / static_cast<double>(m.original_gzip_bytes);
    m.at_sigma = coverage(cloud.points(), sigmas, reconstruction.points, 1.0);
    m.at_2sigma = coverage(cloud.points(), sigmas, reconstruction.points, 2.0);
    if (m.data_points > 0) {
        const double n = static_cast<double>(m.data_points);
        m.ceiling_inlier_rate =
            static_cast<double>(count_within(cloud.points(), sparse, sigmas, true, 1.0)) / n;
        m.ceiling_inlier_rate_2sigma =
            static_cast<double>(count_within(cloud.points(), sparse, sigmas, true, 2.0)) / n;
    }
    return m;
}

}  // namespace recur3d
