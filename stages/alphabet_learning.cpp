// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/alphabet_learning.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "stages/hash.hpp"

namespace recur3d {
namespace {

// descriptor_squared_distance, the same terms in the same order, but it stops once the partial
// sum reaches `bound` (a feature's current best): the terms are ≥ 0 and rounding is monotone, so
// the full sum could not be < bound either. Sums below the bound are bit-identical to the full one.
double bounded_squared_distance(std::span<const float> a, std::span<const float> b, double bound) {
    if (a.size() != b.size()) return descriptor_squared_distance(a, b);  // throws
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
        s += d * d;
        if ((i & 7) == 7 && s >= bound) return s;
    }
    return s;
}

}  // namespace

AlphabetLearner::AlphabetLearner(const Dataset& data,
                                 const std::vector<Feature>& features,
                                 const LearnerSettings& settings,
                                 const Alphabet* initial)
    : features_(features),
      settings_(settings),
      cloud_(data),
      sigmas_(compute_sigmas(data, settings.likelihood)),
      constants_(likelihood_constants(sigmas_, settings.likelihood)),
      bands_(cloud_.points(), sigmas_, settings.likelihood.window_sigmas) {
    if (!(settings.delta_m > 0.0)) throw std::invalid_argument("delta_m must be > 0");
    if (cloud_.size() == 0) throw std::invalid_argument("the data set has no points");
    if (cloud_.size() >= kNoWord) throw std::invalid_argument("too many data points (>= 2^32)");
    const double epsilon =
        settings.epsilon_m > 0.0 ? settings.epsilon_m : default_epsilon(settings.delta_m, sigmas_);
    alphabet_.delta_m = settings.delta_m;
    if (!features.empty())
        alphabet_.patch_size = static_cast<int>(
            std::lround(std::sqrt(static_cast<double>(features.front().descriptor.size()))));
    if (initial != nullptr) {
        alphabet_ = *initial;
        for (const Word& w : alphabet_.words) word_points_ += w.points.size();
    }
    // ΔQ searches by blocks of voxels up to 5 smallest search radii: large enough that one search
    // serves many moved representatives, small enough that few of its points miss all of them
    // (on the corridor scene 2^3..2^5 voxels were within 10 % of each other, 2^1 twice as slow).
    grid_ = VoxelReconstruction(epsilon, 5.0 * bands_.finest_radius());
    removed_.assign(features.size(), 0);
    full_recompute();
}

Word AlphabetLearner::make_word(std::uint32_t feature) const {
    if (feature >= features_.size())
        throw std::out_of_range("candidate feature " + std::to_string(feature) + " of " +
                                std::to_string(features_.size()));
    return extract_word(cloud_, features_, feature, settings_.delta_m,
                        settings_.words.thin_to_epsilon ? grid_.epsilon_m() : 0.0,
                        settings_.words.smooth_radius_factor * settings_.delta_m,
                        settings_.words.max_points);
}

void AlphabetLearner::require_still_learning() const {
    if (any_removed_)
        throw std::logic_error("alphabet learning after instance reduction is not supported");
    if (!poses_.empty())
        throw std::logic_error("alphabet learning after pose refinement is not supported");
}

std::vector<InstanceChange> AlphabetLearner::candidate_changes(
    const Word& word, std::vector<double>* distances) const {
    std::vector<double> d2(features_.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, features_.size(), 256),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t f = r.begin(); f != r.end(); ++f)
                              d2[f] = bounded_squared_distance(features_[f].descriptor,
                                                               word.descriptor, best_d2_[f]);
                      });
    // Only d2[f] < best_d2_[f] matters (and is exact); larger sums may be cut short. The
    // candidate gets the next word index, so a tie keeps the feature's current (lower) word,
    // exactly as assign_words decides.
    const auto id = static_cast<std::uint32_t>(alphabet_.words.size());
    std::vector<InstanceChange> changes;
    for (std::size_t f = 0; f < features_.size(); ++f)
        if (d2[f] < best_d2_[f] && within_max_distance(d2[f], settings_.model))
            changes.push_back({static_cast<std::uint32_t>(f), id});
    if (settings_.likelihood.criterion == Criterion::kBytes) {
        // The candidate becomes these features' best word; an instance of it only where it pays
        // (else the feature has no instance: one of its old word no longer is its best word's).
        std::vector<std::uint8_t> pays(changes.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, changes.size(), 16),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t c = r.begin(); c != r.end(); ++c)
                                  pays[c] = instance_pays(changes[c].feature, word) ? 1 : 0;
                          });
        std::size_t kept = 0;
        for (std::size_t c = 0; c < changes.size(); ++c) {
            if (!pays[c]) changes[c].new_word = kNoWord;
            if (changes[c].new_word != instance_word_[changes[c].feature])
                changes[kept++] = changes[c];
        }
        changes.resize(kept);
    }
    if (distances != nullptr) *distances = std::move(d2);
    return changes;
}

// Steps 1–2 (the word points that leave and join voxels, the new representatives) are the
// grid's; step 3, ΔQ_i of the data points near the moved representatives, the σ-band index's.
AlphabetLearner::Delta AlphabetLearner::compute_delta(std::vector<InstanceChange> changes,
                                                      const Word* candidate) const {
    Delta delta;
    delta.changes = std::move(changes);
    for (const InstanceChange& ch : delta.changes)
        delta.delta_instances +=
            (ch.new_word != kNoWord ? 1 : 0) - (instance_word_[ch.feature] != kNoWord ? 1 : 0);
    delta.voxels = grid_.compute_delta(delta.changes, instances(), candidate);
    delta.dq = bands_.weight_changes(delta.voxels.moves(), delta.voxels.block_starts());
    return delta;
}

// ln L for R̂ of size m after the weight changes dq: Σ ln f_i + Σ_i max(u_i − ln m, 0), where the
// untouched points' part comes from the sorted excesses (binary search + suffix sum) and the
// touched points swap their old term for the new one.
double AlphabetLearner::log_likelihood_at(
    std::size_t m, std::span<const std::pair<std::uint32_t, std::int64_t>> dq) const {
    if (m == 0) return constants_.floor_log_sum;
    const double t = std::log(static_cast<double>(m));
    const double tail = excess_.tail(t);
    double diff = 0.0;
    for (const auto& [i, d] : dq) {
        const double u_old = point_excess(q_[i], constants_.c0);
        const double u_new = point_excess(q_[i] + d, constants_.c0);
        diff += std::max(u_new - t, 0.0) - std::max(u_old - t, 0.0);
    }
    return constants_.floor_log_sum + (tail + diff);
}

BicTerms AlphabetLearner::current() const {
    return make_bic_terms(log_likelihood_at(grid_.size(), {}), word_points_, instances_,
                          grid_.size(), cloud_.size(), covered_, settings_.likelihood);
}

std::vector<BicTerms> AlphabetLearner::evaluate(
    std::span<const std::uint32_t> candidate_features) const {
    require_still_learning();
    std::vector<BicTerms> out(candidate_features.size());
    tbb::parallel_for(std::size_t{0}, candidate_features.size(), [&](std::size_t i) {
        const Word word = make_word(candidate_features[i]);
        const Delta delta = compute_delta(candidate_changes(word, nullptr), &word);
        out[i] =
            terms_after(delta, word_points_ + word.points.size(), static_cast<std::int64_t>(i));
    });
    return out;
}

BicTerms AlphabetLearner::terms_after(const Delta& delta,
                                      std::size_t word_points,
                                      std::int64_t index) const {
    const std::size_t m = size_after(delta);
    std::int64_t covered_change = 0;
    for (const auto& [i, d] : delta.dq)
        covered_change += (q_[i] + d > 0 ? 1 : 0) - (q_[i] > 0 ? 1 : 0);
    return make_bic_terms(
        log_likelihood_at(m, delta.dq), word_points,
        static_cast<std::size_t>(static_cast<std::int64_t>(instances_) + delta.delta_instances), m,
        cloud_.size(),
        static_cast<std::size_t>(static_cast<std::int64_t>(covered_) + covered_change),
        settings_.likelihood, index);
}

bool AlphabetLearner::instance_pays(std::uint32_t feature, const Word& w) const {
    if (settings_.likelihood.criterion != Criterion::kBytes) return true;
    const double needed =
        settings_.likelihood.bits_per_instance / settings_.likelihood.bits_per_point;
    const Eigen::Isometry3d& T = instances().pose(feature);
    // Distinct data points near the placed word points, counted until they are enough: an open
    // table of the indices seen (most instances that pay reach the count after a few points).
    std::vector<std::uint32_t> seen(64, kNoWord);
    std::size_t distinct = 0;
    std::vector<std::pair<std::uint32_t, std::int64_t>> near;
    for (const Point3f& s : w.points) {
        near.clear();
        bands_.gather(place(T, s), 1, near);
        for (const auto& [i, weight] : near) {
            if (2 * (distinct + 1) > seen.size()) {  // keep the load at most 1/2
                std::vector<std::uint32_t> bigger(2 * seen.size(), kNoWord);
                for (std::uint32_t v : seen)
                    if (v != kNoWord)
                        for (std::size_t k = mix64(v) & (bigger.size() - 1);;
                             k = (k + 1) & (bigger.size() - 1))
                            if (bigger[k] == kNoWord) {
                                bigger[k] = v;
                                break;
                            }
                seen.swap(bigger);
            }
            for (std::size_t k = mix64(i) & (seen.size() - 1);; k = (k + 1) & (seen.size() - 1)) {
                if (seen[k] == i) break;
                if (seen[k] == kNoWord) {
                    seen[k] = i;
                    ++distinct;
                    break;
                }
            }
        }
        if (static_cast<double>(distinct) > needed) return true;
    }
    return false;
}

BicTerms AlphabetLearner::evaluate_from_scratch(std::uint32_t candidate_feature) const {
    require_still_learning();
    Alphabet a = alphabet_;
    a.words.push_back(make_word(candidate_feature));
    Model m = build_model(a, features_, settings_.model);
    if (settings_.likelihood.criterion == Criterion::kBytes)
        std::erase_if(m.instances, [&](const Instance& i) {
            return !instance_pays(i.feature, a.words[i.word]);
        });
    const Reconstruction r = reconstruct(a, m, grid_.epsilon_m());
    return evaluate_bic(cloud_.points(), sigmas_, r.points,
                        word_points_ + a.words.back().points.size(), m.instances.size(),
                        settings_.likelihood);
}

BicTerms AlphabetLearner::accept(std::uint32_t candidate_feature) {
    require_still_learning();
    Word word = make_word(candidate_feature);
    std::vector<double> d2;
    Delta delta = compute_delta(candidate_changes(word, &d2), &word);
    const auto id = static_cast<std::uint32_t>(alphabet_.words.size());
    word_points_ += word.points.size();
    alphabet_.words.push_back(std::move(word));
    accepted_.push_back(candidate_feature);
    // The new word is the best of every feature it matches better (as candidate_changes
    // decided), whether or not an instance of it was placed there.
    for (std::size_t f = 0; f < features_.size(); ++f)
        if (d2[f] < best_d2_[f] && within_max_distance(d2[f], settings_.model)) {
            best_word_[f] = id;
            best_d2_[f] = d2[f];
        }
    apply(delta);
    return current();
}

AlphabetLearner::RemovalEffect AlphabetLearner::evaluate_removal(std::uint32_t feature) const {
    if (instance_word_[feature] == kNoWord)
        throw std::logic_error("feature " + std::to_string(feature) + " has no instance");
    const Delta delta = compute_delta({{feature, kNoWord}}, nullptr);
    RemovalEffect e;
    e.reconstruction_size = size_after(delta);
    e.log_likelihood = log_likelihood_at(e.reconstruction_size, delta.dq);
    e.log_likelihood_fixed_m = log_likelihood_at(grid_.size(), delta.dq);
    e.terms = terms_after(delta, word_points_, -1);
    return e;
}

BicTerms AlphabetLearner::remove_instance(std::uint32_t feature) {
    if (instance_word_[feature] == kNoWord)
        throw std::logic_error("feature " + std::to_string(feature) + " has no instance");
    const Delta delta = compute_delta({{feature, kNoWord}}, nullptr);
    removed_[feature] = 1;
    any_removed_ = true;
    apply(delta);
    return current();
}

BicTerms AlphabetLearner::set_instance_poses(std::vector<Eigen::Isometry3d> poses) {
    if (poses.size() != features_.size())
        throw std::invalid_argument("set_instance_poses: " + std::to_string(poses.size()) +
                                    " poses for " + std::to_string(features_.size()) + " features");
    poses_ = std::move(poses);
    full_recompute();
    return current();
}

void AlphabetLearner::apply(const Delta& delta) {
    // The grid first: a delta worked out in passes is worked out again from the old words (a
    // candidate is in the alphabet by now, at its id).
    grid_.apply(delta.voxels, delta.changes, instances(), nullptr);
    for (const InstanceChange& c : delta.changes) instance_word_[c.feature] = c.new_word;
    instances_ =
        static_cast<std::size_t>(static_cast<std::int64_t>(instances_) + delta.delta_instances);
    std::vector<std::int64_t> old_q(delta.dq.size());
    for (std::size_t k = 0; k < delta.dq.size(); ++k) {
        old_q[k] = q_[delta.dq[k].first];
        q_[delta.dq[k].first] += delta.dq[k].second;
        covered_ = covered_ + (q_[delta.dq[k].first] > 0 ? 1 : 0) - (old_q[k] > 0 ? 1 : 0);
    }
    update_excess_table(delta.dq, old_q);
}

void AlphabetLearner::rebuild_excess_table() {
    std::vector<double> u;
    for (std::int64_t q : q_)
        if (q > 0) u.push_back(point_excess(q, constants_.c0));
    excess_.assign(std::move(u));
}

// Only the changed points' excesses leave and join the table: instance reduction applies
// thousands of small changes.
void AlphabetLearner::update_excess_table(
    std::span<const std::pair<std::uint32_t, std::int64_t>> dq,
    std::span<const std::int64_t> old_q) {
    std::vector<double> gone;
    std::vector<double> added;
    for (std::size_t k = 0; k < dq.size(); ++k) {
        if (old_q[k] > 0) gone.push_back(point_excess(old_q[k], constants_.c0));
        const std::int64_t now = q_[dq[k].first];
        if (now > 0) added.push_back(point_excess(now, constants_.c0));
    }
    excess_.update(std::move(gone), std::move(added));
}

BicTerms AlphabetLearner::full_recompute() {
    const Assignment a = assign_words(alphabet_, features_, settings_.model);
    best_word_ = a.word;
    best_d2_ = a.squared_distance;
    instance_word_.assign(features_.size(), kNoWord);
    instances_ = 0;
    std::vector<std::uint8_t> pays(features_.size(), 1);
    if (settings_.likelihood.criterion == Criterion::kBytes)
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, features_.size(), 64),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t f = r.begin(); f != r.end(); ++f)
                                  if (best_word_[f] != kNoWord)
                                      pays[f] = instance_pays(static_cast<std::uint32_t>(f),
                                                              alphabet_.words[best_word_[f]])
                                                    ? 1
                                                    : 0;
                          });
    for (std::size_t f = 0; f < features_.size(); ++f) {
        if (removed_[f] || best_word_[f] == kNoWord || !pays[f]) continue;
        instance_word_[f] = best_word_[f];
        ++instances_;
    }
    word_points_ = 0;
    for (const Word& w : alphabet_.words) word_points_ += w.points.size();

    const PointCloud reps = grid_.rebuild(instances());
    q_ = neighbour_weights(cloud_.points(), sigmas_, reps, settings_.likelihood.window_sigmas);
    rebuild_excess_table();
    covered_ = static_cast<std::size_t>(
        std::count_if(q_.begin(), q_.end(), [](std::int64_t q) { return q > 0; }));
    return make_bic_terms(log_likelihood_from_weights(q_, grid_.size(), constants_), word_points_,
                          instances_, grid_.size(), cloud_.size(), covered_, settings_.likelihood);
}

Model AlphabetLearner::model() const {
    const InstanceSet set = instances();
    Model m;
    for (std::uint32_t f = 0; f < features_.size(); ++f)
        if (instance_word_[f] != kNoWord)
            m.instances.push_back({instance_word_[f], set.pose(f), f});
    return m;
}

AlphabetLearner::Coverage AlphabetLearner::coverage() const {
    Coverage c;
    c.covered = static_cast<std::size_t>(
        std::count_if(q_.begin(), q_.end(), [](std::int64_t q) { return q > 0; }));
    if (grid_.size() > 0)
        c.explained = excess_.count_above(std::log(static_cast<double>(grid_.size())));
    return c;
}

}  // namespace recur3d
