// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/feature_extraction.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <optional>

#include "stages/knn.hpp"

namespace recur3d {

FeatureCounts DatasetFeatures::total() const {
    FeatureCounts t;
    for (const FeatureCounts& c : scans) {
        t.points += c.points;
        t.interest += c.interest;
        t.uniform += c.uniform;
        t.normal_delta += c.normal_delta;
        t.normal_view += c.normal_view;
        t.rejected_support += c.rejected_support;
        t.interest_candidates += c.interest_candidates;
    }
    return t;
}

namespace {

// Points within δ of the feature point (strictly, as compute_feature counts its support) among
// the hits of its radius query, in any order.
std::uint32_t support_within(const std::vector<Neighbor>& hits, double delta) {
    const auto r = static_cast<float>(delta);
    return static_cast<std::uint32_t>(std::count_if(
        hits.begin(), hits.end(), [&](const Neighbor& h) { return h.squared_dist < r * r; }));
}

}  // namespace

FeatureSites find_feature_sites(const Scan& scan, const FeatureConfig& config) {
    const double delta = config.delta_m;
    const double cell = config.descriptor.patch_radius_factor * delta;
    if (scan.points.empty()) return {RadiusGrid(scan.points, cell), {}, {}, 0};
    // The grid and the range image's responses need nothing of each other: side by side.
    std::optional<RadiusGrid> grid;
    std::vector<float> response;
    tbb::parallel_invoke([&] { grid.emplace(scan.points, cell); },
                         [&] {
                             if (!config.interest.enabled) return;
                             const RangeImage image(scan, config.range_image);
                             response = interest_responses(image, delta, config.interest,
                                                           scan.points.size());
                         });
    FeatureSites sites{std::move(*grid), {}, {}, 0};
    if (config.interest.enabled) {
        InterestPoints interest =
            select_interest_points(scan, response, sites.grid, delta, config.interest);
        sites.interest = std::move(interest.points);
        sites.interest_candidates = interest.candidates;
    }
    sites.uniform =
        poisson_disk_cover(scan.points, sites.interest, config.cover.radius_factor * delta);
    return sites;
}

ScanFeatures describe_feature_sites(const Scan& scan,
                                    const FeatureSites& sites,
                                    std::uint32_t scan_index,
                                    const FeatureConfig& config) {
    ScanFeatures out;
    out.counts.points = scan.points.size();
    if (scan.points.empty()) return out;
    const double delta = config.delta_m;
    out.counts.interest_candidates = sites.interest_candidates;
    const std::size_t n_interest = sites.interest.size();
    const std::size_t n = n_interest + sites.uniform.size();
    std::vector<Feature> all(n);
    // One radius query per feature serves the patch (patch_radius_factor·δ), the normal (its δ/2
    // prefix), frame and support (the δ prefix); each slot is written by exactly one task.
    const auto reach = static_cast<float>(config.descriptor.patch_radius_factor * delta);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 32),
        [&](const tbb::blocked_range<std::size_t>& range) {
            std::vector<Neighbor> hits;
            for (std::size_t k = range.begin(); k != range.end(); ++k) {
                const std::uint32_t i =
                    k < n_interest ? sites.interest[k] : sites.uniform[k - n_interest];
                // Sorted only if the site has the support (most sites below it are dropped).
                sites.grid.radius_search_unsorted(scan.points[i], reach, hits);
                const std::uint32_t support = support_within(hits, delta);
                if (support < config.cover.min_support) {
                    // dropped below: not worth its normal, frame and descriptor
                    all[k].point_index = i;
                    all[k].support = support;
                } else {
                    std::sort(hits.begin(), hits.end(), nearer);
                    all[k] = compute_feature(scan, i, hits, delta, config.descriptor);
                }
                all[k].kind = k < n_interest ? FeatureKind::kInterest : FeatureKind::kUniform;
                all[k].scan = scan_index;
            }
        });

    out.features.reserve(n);
    for (Feature& f : all) {
        if (f.support < config.cover.min_support) {
            ++out.counts.rejected_support;
            continue;
        }
        if (f.kind == FeatureKind::kInterest)
            ++out.counts.interest;
        else
            ++out.counts.uniform;
        if (f.normal_source == NormalSource::kPcaDelta) ++out.counts.normal_delta;
        if (f.normal_source == NormalSource::kViewDirection) ++out.counts.normal_view;
        out.features.push_back(std::move(f));
    }
    return out;
}

ScanFeatures extract_scan_features(const Scan& scan,
                                   std::uint32_t scan_index,
                                   const FeatureConfig& config) {
    return describe_feature_sites(scan, find_feature_sites(scan, config), scan_index, config);
}

DatasetFeatures extract_features(const Dataset& data, const FeatureConfig& config) {
    std::vector<ScanFeatures> per_scan(data.scans.size());
    tbb::parallel_for(std::size_t{0}, data.scans.size(), [&](std::size_t s) {
        per_scan[s] = extract_scan_features(data.scans[s], static_cast<std::uint32_t>(s), config);
    });
    DatasetFeatures out;
    std::size_t total = 0;
    for (const ScanFeatures& s : per_scan) total += s.features.size();
    out.features.reserve(total);
    out.scan_begin.push_back(0);
    for (ScanFeatures& s : per_scan) {
        for (Feature& f : s.features) out.features.push_back(std::move(f));
        out.scans.push_back(s.counts);
        out.scan_begin.push_back(out.features.size());
    }
    return out;
}

}  // namespace recur3d
