// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/alphabet_learning.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "stages/hash.hpp"

namespace recur3d {
namespace {

std::uint32_t key_feature(std::uint64_t key) { return static_cast<std::uint32_t>(key >> 32); }
std::uint32_t key_point(std::uint64_t key) { return static_cast<std::uint32_t>(key & 0xffffffffU); }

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

std::uint32_t AlphabetLearner::VoxelMap::find(std::uint64_t key) const {
    if (keys_.empty()) return kNoWord;
    const std::size_t mask = keys_.size() - 1;
    for (std::size_t i = mix64(key) & mask;; i = (i + 1) & mask) {
        if (keys_[i] == key) return slots_[i];
        if (keys_[i] == kEmpty) return kNoWord;
    }
}

void AlphabetLearner::VoxelMap::insert(std::uint64_t key, std::uint32_t slot) {
    if (2 * (size_ + 1) > keys_.size()) {  // keep the load at most 1/2
        std::vector<std::uint64_t> old_keys(std::max<std::size_t>(64, 2 * keys_.size()), kEmpty);
        std::vector<std::uint32_t> old_slots(old_keys.size(), kNoWord);
        old_keys.swap(keys_);
        old_slots.swap(slots_);
        size_ = 0;
        for (std::size_t i = 0; i < old_keys.size(); ++i)
            if (old_keys[i] != kEmpty) insert(old_keys[i], old_slots[i]);
    }
    const std::size_t mask = keys_.size() - 1;
    std::size_t i = mix64(key) & mask;
    while (keys_[i] != kEmpty && keys_[i] != key) i = (i + 1) & mask;
    if (keys_[i] == kEmpty) ++size_;
    keys_[i] = key;
    slots_[i] = slot;
}

void AlphabetLearner::VoxelMap::clear() {
    keys_.clear();
    slots_.clear();
    size_ = 0;
}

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
    epsilon_ =
        settings.epsilon_m > 0.0 ? settings.epsilon_m : default_epsilon(settings.delta_m, sigmas_);
    alphabet_.delta_m = settings.delta_m;
    if (!features.empty())
        alphabet_.patch_size = static_cast<int>(
            std::lround(std::sqrt(static_cast<double>(features.front().descriptor.size()))));
    if (initial != nullptr) {
        alphabet_ = *initial;
        for (const Word& w : alphabet_.words) word_points_ += w.points.size();
    }
    // Blocks of up to 5 smallest search radii: large enough that one search serves many moved
    // representatives, small enough that few of its points miss all of them (on the corridor
    // scene 2^3..2^5 voxels were within 10 % of each other, 2^1 twice as slow).
    while (block_bits_ < 8 && std::ldexp(epsilon_, block_bits_ + 1) <= 5.0 * bands_.finest_radius())
        ++block_bits_;
    removed_.assign(features.size(), 0);
    full_recompute();
}

const Word& AlphabetLearner::word_of(std::uint32_t id, const Word* candidate) const {
    return id < alphabet_.words.size() ? alphabet_.words[id] : *candidate;
}

Word AlphabetLearner::make_word(std::uint32_t feature) const {
    if (feature >= features_.size())
        throw std::out_of_range("candidate feature " + std::to_string(feature) + " of " +
                                std::to_string(features_.size()));
    return extract_word(cloud_, features_, feature, settings_.delta_m,
                        settings_.words.thin_to_epsilon ? epsilon_ : 0.0,
                        settings_.words.smooth_radius_factor * settings_.delta_m);
}

// The voxel key (x, y, z with 21 bits each) with its bits regrouped as (x, y, z >> b)(x, y, z low b
// bits): a bijection, so sorting by it keeps each voxel's entries together and puts the voxels of
// one block of 2^b × 2^b × 2^b next to each other.
std::uint64_t AlphabetLearner::block_order(std::uint64_t voxel) const {
    const int b = block_bits_;
    const std::uint64_t axis = (std::uint64_t{1} << 21) - 1;
    const std::uint64_t low = (std::uint64_t{1} << b) - 1;
    const std::uint64_t x = (voxel >> 42) & axis, y = (voxel >> 21) & axis, z = voxel & axis;
    const int hb = 21 - b;
    const std::uint64_t high = (((x >> b) << hb | (y >> b)) << hb) | (z >> b);
    return (high << (3 * b)) | ((x & low) << (2 * b)) | ((y & low) << b) | (z & low);
}

void AlphabetLearner::require_still_learning() const {
    if (any_removed_)
        throw std::logic_error("alphabet learning after instance reduction is not supported");
    if (!poses_.empty())
        throw std::logic_error("alphabet learning after pose refinement is not supported");
}

std::vector<AlphabetLearner::Change> AlphabetLearner::candidate_changes(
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
    std::vector<Change> changes;
    for (std::size_t f = 0; f < features_.size(); ++f)
        if (d2[f] < best_d2_[f] && within_max_distance(d2[f], settings_.model))
            changes.push_back({static_cast<std::uint32_t>(f), id});
    if (distances != nullptr) *distances = std::move(d2);
    return changes;
}

AlphabetLearner::Delta AlphabetLearner::compute_delta(std::vector<Change> changes,
                                                      const Word* candidate) const {
    Delta delta;
    delta.changes = std::move(changes);
    // 1. The word points that leave and join voxels.
    std::vector<std::size_t> offset(delta.changes.size() + 1, 0);
    for (std::size_t c = 0; c < delta.changes.size(); ++c) {
        const Change& ch = delta.changes[c];
        const std::uint32_t old_word = instance_word_[ch.feature];
        std::size_t n = 0;
        if (old_word != kNoWord) n += alphabet_.words[old_word].points.size();
        if (ch.new_word != kNoWord) n += word_of(ch.new_word, candidate).points.size();
        offset[c + 1] = offset[c] + n;
        delta.delta_instances += (ch.new_word != kNoWord ? 1 : 0) - (old_word != kNoWord ? 1 : 0);
    }
    delta.entries.resize(offset.back());
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, delta.changes.size(), 16),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t c = r.begin(); c != r.end(); ++c) {
                const Change& ch = delta.changes[c];
                const Eigen::Isometry3d& T = instance_pose(ch.feature);
                std::size_t e = offset[c];
                const auto emit = [&](std::uint32_t word_id, bool add) {
                    const Word& w = word_of(word_id, candidate);
                    for (std::size_t p = 0; p < w.points.size(); ++p) {
                        const Point3f pos = place(T, w.points[p]);
                        const std::uint64_t voxel = voxel_key(pos, epsilon_);
                        delta.entries[e++] = {
                            block_order(voxel),
                            voxel,
                            contributor_key(ch.feature, static_cast<std::uint32_t>(p)),
                            pos,
                            word_id,
                            add};
                    }
                };
                if (instance_word_[ch.feature] != kNoWord) emit(instance_word_[ch.feature], false);
                if (ch.new_word != kNoWord) emit(ch.new_word, true);
            }
        });
    // A total order, so the parallel sort gives the same sequence whatever the thread count.
    tbb::parallel_sort(delta.entries.begin(), delta.entries.end(),
                       [](const Entry& a, const Entry& b) {
                           if (a.order != b.order) return a.order < b.order;
                           if (a.add != b.add) return b.add;
                           return a.key < b.key;
                       });

    // 2. Per touched voxel: the new representative (smallest remaining contributor key). Chunks
    // of whole voxels run in parallel; their outputs are joined in chunk order.
    struct Moved {  // a representative that leaves, joins or moves within one voxel
        RepresentativeMove move;
        std::uint64_t block;
    };
    std::vector<std::size_t> cuts{0};
    const std::size_t n_entries = delta.entries.size();
    const std::size_t chunk = std::max<std::size_t>(4096, n_entries / 64 + 1);
    while (cuts.back() < n_entries) {
        std::size_t c = std::min(n_entries, cuts.back() + chunk);
        while (c < n_entries && delta.entries[c].voxel == delta.entries[c - 1].voxel) ++c;
        cuts.push_back(c);
    }
    const std::size_t n_chunks = cuts.size() - 1;
    std::vector<std::vector<Group>> chunk_groups(n_chunks);
    std::vector<std::vector<Moved>> chunk_moved(n_chunks);
    std::vector<std::int64_t> chunk_dm(n_chunks, 0);
    tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t ci) {
        const std::vector<std::uint64_t> no_keys;
        auto& groups = chunk_groups[ci];
        auto& moved = chunk_moved[ci];
        for (std::size_t b = cuts[ci]; b < cuts[ci + 1];) {
            std::size_t e = b;
            while (e < cuts[ci + 1] && delta.entries[e].voxel == delta.entries[b].voxel) ++e;
            std::size_t mid = b;
            while (mid < e && !delta.entries[mid].add) ++mid;
            Group g{b, mid, e, kNoWord, false, 0, Point3f::Zero(), kNoWord};
            g.slot = voxel_index_.find(delta.entries[b].voxel);
            const Voxel* vox = g.slot != kNoWord ? &voxels_[g.slot] : nullptr;
            const std::vector<std::uint64_t>& old_keys = vox != nullptr ? vox->keys : no_keys;
            std::size_t oi = 0;
            std::size_t ri = b;
            while (oi < old_keys.size()) {
                while (ri < mid && delta.entries[ri].key < old_keys[oi]) ++ri;
                if (ri < mid && delta.entries[ri].key == old_keys[oi]) {
                    ++oi;
                    ++ri;
                } else {
                    break;
                }
            }
            bool from_add = false;
            if (oi < old_keys.size() && (mid == e || old_keys[oi] < delta.entries[mid].key)) {
                g.has_rep = true;
                g.rep_key = old_keys[oi];
                if (oi == 0) {
                    g.rep_position = vox->rep;
                    g.rep_word = vox->word;
                } else {  // an unchanged feature's point becomes the representative
                    const std::uint32_t f = key_feature(g.rep_key);
                    g.rep_word = instance_word_[f];
                    g.rep_position = place(
                        instance_pose(f), alphabet_.words[g.rep_word].points[key_point(g.rep_key)]);
                }
            } else if (mid < e) {
                g.has_rep = true;
                from_add = true;
                g.rep_key = delta.entries[mid].key;
                g.rep_position = delta.entries[mid].position;
                g.rep_word = delta.entries[mid].word;
            }
            const bool old_has = !old_keys.empty();
            // A representative taken from the added points may sit elsewhere even with the old
            // key (same feature, new word), so it always counts as moved.
            const bool changed =
                old_has != g.has_rep || (old_has && (old_keys.front() != g.rep_key || from_add));
            if (changed)
                moved.push_back(
                    {{old_has ? vox->rep : Point3f::Zero(), g.rep_position, old_has, g.has_rep},
                     delta.entries[b].order >> (3 * block_bits_)});
            chunk_dm[ci] += (g.has_rep ? 1 : 0) - (old_has ? 1 : 0);
            groups.push_back(g);
            b = e;
        }
    });
    // Joined with exact reservations, each chunk freed once copied, so the peak is not twice the
    // groups of a candidate that touches most voxels.
    std::size_t n_groups = 0, n_moved = 0;
    for (std::size_t ci = 0; ci < n_chunks; ++ci) {
        n_groups += chunk_groups[ci].size();
        n_moved += chunk_moved[ci].size();
    }
    delta.groups.reserve(n_groups);
    std::vector<Moved> moved;
    moved.reserve(n_moved);
    for (std::size_t ci = 0; ci < n_chunks; ++ci) {
        delta.groups.insert(delta.groups.end(), chunk_groups[ci].begin(), chunk_groups[ci].end());
        moved.insert(moved.end(), chunk_moved[ci].begin(), chunk_moved[ci].end());
        std::vector<Group>().swap(chunk_groups[ci]);
        std::vector<Moved>().swap(chunk_moved[ci]);
        delta.delta_m += chunk_dm[ci];
    }

    // 3. ΔQ_i of the data points near moved representatives: exact integer sums, so neither the
    // chunking nor the order of accumulation changes the result.
    // One search per block of voxels (runs of equal `block`, contiguous by the sort order).
    std::vector<std::size_t> runs{0};
    for (std::size_t i = 1; i <= moved.size(); ++i)
        if (i == moved.size() || moved[i].block != moved[i - 1].block) runs.push_back(i);
    const std::size_t n_runs = runs.size() - 1;
    const std::size_t per_chunk = 16;
    const std::size_t n_gather = (n_runs + per_chunk - 1) / per_chunk;
    const auto gather_chunk = [&](std::size_t ci,
                                  std::vector<std::pair<std::uint32_t, std::int64_t>>& pairs) {
        std::vector<RepresentativeMove> run;
        const std::size_t end = std::min(n_runs, (ci + 1) * per_chunk);
        for (std::size_t r = ci * per_chunk; r < end; ++r) {
            run.clear();
            for (std::size_t i = runs[r]; i < runs[r + 1]; ++i) run.push_back(moved[i].move);
            bands_.gather_moves(run, pairs);
        }
    };
    // Integer sums: any grouping and order of the additions gives the same ΔQ.
    if (moved.size() * 64 < q_.size()) {
        // Few moves (instance reduction, most later candidates): the pairs, sorted by point and
        // summed, instead of a pass over all N points.
        std::vector<std::vector<std::pair<std::uint32_t, std::int64_t>>> chunk_pairs(n_gather);
        tbb::parallel_for(std::size_t{0}, n_gather,
                          [&](std::size_t ci) { gather_chunk(ci, chunk_pairs[ci]); });
        std::vector<std::pair<std::uint32_t, std::int64_t>> pairs;
        for (const auto& c : chunk_pairs) pairs.insert(pairs.end(), c.begin(), c.end());
        std::sort(pairs.begin(), pairs.end(),
                  [](const auto& x, const auto& y) { return x.first < y.first; });
        for (std::size_t k = 0; k < pairs.size();) {
            std::int64_t sum = 0;
            std::size_t e = k;
            while (e < pairs.size() && pairs[e].first == pairs[k].first) sum += pairs[e++].second;
            if (sum != 0) delta.dq.emplace_back(pairs[k].first, sum);
            k = e;
        }
        return delta;
    }
    // Many moves: each chunk folds its pairs into acc as soon as it has them, so memory stays
    // bounded by the chunks in flight even when a candidate moves every representative (the
    // first words of a large data set): keeping all pairs until the end took tens of GB on the
    // 31-scan corridor.
    std::vector<std::int64_t> acc(q_.size(), 0);
    tbb::parallel_for(std::size_t{0}, n_gather, [&](std::size_t ci) {
        std::vector<std::pair<std::uint32_t, std::int64_t>> pairs;
        gather_chunk(ci, pairs);
        for (const auto& [i, w] : pairs)
            std::atomic_ref<std::int64_t>(acc[i]).fetch_add(w, std::memory_order_relaxed);
    });
    for (std::size_t i = 0; i < acc.size(); ++i)
        if (acc[i] != 0) delta.dq.emplace_back(static_cast<std::uint32_t>(i), acc[i]);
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
    return make_bic_terms(log_likelihood_at(occupied_, {}), word_points_, instances_, occupied_,
                          cloud_.size(), settings_.likelihood);
}

std::vector<BicTerms> AlphabetLearner::evaluate(
    std::span<const std::uint32_t> candidate_features) const {
    require_still_learning();
    std::vector<BicTerms> out(candidate_features.size());
    tbb::parallel_for(std::size_t{0}, candidate_features.size(), [&](std::size_t i) {
        const Word word = make_word(candidate_features[i]);
        const Delta delta = compute_delta(candidate_changes(word, nullptr), &word);
        const auto m =
            static_cast<std::size_t>(static_cast<std::int64_t>(occupied_) + delta.delta_m);
        out[i] = make_bic_terms(
            log_likelihood_at(m, delta.dq), word_points_ + word.points.size(),
            static_cast<std::size_t>(static_cast<std::int64_t>(instances_) + delta.delta_instances),
            m, cloud_.size(), settings_.likelihood, static_cast<std::int64_t>(i));
    });
    return out;
}

BicTerms AlphabetLearner::evaluate_from_scratch(std::uint32_t candidate_feature) const {
    require_still_learning();
    Alphabet a = alphabet_;
    a.words.push_back(make_word(candidate_feature));
    const Model m = build_model(a, features_, settings_.model);
    const Reconstruction r = reconstruct(a, m, epsilon_);
    return evaluate_bic(cloud_.points(), sigmas_, r.points,
                        word_points_ + a.words.back().points.size(), m.instances.size(),
                        settings_.likelihood);
}

BicTerms AlphabetLearner::accept(std::uint32_t candidate_feature) {
    require_still_learning();
    Word word = make_word(candidate_feature);
    std::vector<double> d2;
    Delta delta = compute_delta(candidate_changes(word, &d2), &word);
    word_points_ += word.points.size();
    alphabet_.words.push_back(std::move(word));
    accepted_.push_back(candidate_feature);
    for (const Change& c : delta.changes) {
        best_word_[c.feature] = c.new_word;
        best_d2_[c.feature] = d2[c.feature];
    }
    apply(delta);
    return current();
}

AlphabetLearner::RemovalEffect AlphabetLearner::evaluate_removal(std::uint32_t feature) const {
    if (!has_instance(feature))
        throw std::logic_error("feature " + std::to_string(feature) + " has no instance");
    const Delta delta = compute_delta({{feature, kNoWord}}, nullptr);
    RemovalEffect e;
    e.reconstruction_size =
        static_cast<std::size_t>(static_cast<std::int64_t>(occupied_) + delta.delta_m);
    e.log_likelihood = log_likelihood_at(e.reconstruction_size, delta.dq);
    e.log_likelihood_fixed_m = log_likelihood_at(occupied_, delta.dq);
    return e;
}

BicTerms AlphabetLearner::remove_instance(std::uint32_t feature) {
    if (!has_instance(feature))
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
    for (const Change& c : delta.changes) instance_word_[c.feature] = c.new_word;
    for (const Group& g : delta.groups) {
        std::uint32_t slot = g.slot;
        if (slot == kNoWord) {
            slot = static_cast<std::uint32_t>(voxels_.size());
            voxels_.emplace_back();
            voxel_index_.insert(delta.entries[g.begin].voxel, slot);
        }
        Voxel& v = voxels_[slot];
        std::vector<std::uint64_t> kept;
        kept.reserve(v.keys.size() + (g.end - g.mid));
        std::size_t ri = g.begin;
        for (std::uint64_t k : v.keys) {  // old keys minus the removed ones (both ascending)
            while (ri < g.mid && delta.entries[ri].key < k) ++ri;
            if (ri < g.mid && delta.entries[ri].key == k) {
                ++ri;
                continue;
            }
            kept.push_back(k);
        }
        const std::size_t n_kept = kept.size();
        for (std::size_t a = g.mid; a < g.end; ++a) kept.push_back(delta.entries[a].key);
        std::inplace_merge(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(n_kept),
                           kept.end());
        v.keys = std::move(kept);
        v.rep = g.rep_position;
        v.word = g.has_rep ? g.rep_word : kNoWord;
    }
    occupied_ = static_cast<std::size_t>(static_cast<std::int64_t>(occupied_) + delta.delta_m);
    instances_ =
        static_cast<std::size_t>(static_cast<std::int64_t>(instances_) + delta.delta_instances);
    std::vector<std::int64_t> old_q(delta.dq.size());
    for (std::size_t k = 0; k < delta.dq.size(); ++k) {
        old_q[k] = q_[delta.dq[k].first];
        q_[delta.dq[k].first] += delta.dq[k].second;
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
    for (std::size_t f = 0; f < features_.size(); ++f) {
        if (removed_[f] || best_word_[f] == kNoWord) continue;
        instance_word_[f] = best_word_[f];
        ++instances_;
    }
    word_points_ = 0;
    for (const Word& w : alphabet_.words) word_points_ += w.points.size();

    // The voxel grid from scratch, every contributor of every instance.
    struct Item {
        std::uint64_t voxel;
        std::uint64_t key;
    };
    std::vector<Item> items;
    for (std::size_t f = 0; f < features_.size(); ++f) {
        const std::uint32_t w = instance_word_[f];
        if (w == kNoWord) continue;
        const auto& pts = alphabet_.words[w].points;
        for (std::size_t p = 0; p < pts.size(); ++p)
            items.push_back(
                {voxel_key(place(instance_pose(static_cast<std::uint32_t>(f)), pts[p]), epsilon_),
                 contributor_key(static_cast<std::uint32_t>(f), static_cast<std::uint32_t>(p))});
    }
    tbb::parallel_sort(items.begin(), items.end(), [](const Item& x, const Item& y) {
        return x.voxel != y.voxel ? x.voxel < y.voxel : x.key < y.key;
    });
    voxel_index_.clear();
    voxels_.clear();
    PointCloud reps;
    for (std::size_t b = 0; b < items.size();) {
        Voxel v;
        std::size_t e = b;
        while (e < items.size() && items[e].voxel == items[b].voxel)
            v.keys.push_back(items[e++].key);
        const std::uint32_t f = key_feature(v.keys.front());
        v.word = instance_word_[f];
        v.rep = place(instance_pose(f), alphabet_.words[v.word].points[key_point(v.keys.front())]);
        reps.push_back(v.rep);
        voxel_index_.insert(items[b].voxel, static_cast<std::uint32_t>(voxels_.size()));
        voxels_.push_back(std::move(v));
        b = e;
    }
    occupied_ = voxels_.size();
    q_ = neighbour_weights(cloud_.points(), sigmas_, reps, settings_.likelihood.window_sigmas);
    rebuild_excess_table();
    return make_bic_terms(log_likelihood_from_weights(q_, occupied_, constants_), word_points_,
                          instances_, occupied_, cloud_.size(), settings_.likelihood);
}

Model AlphabetLearner::model() const {
    Model m;
    for (std::size_t f = 0; f < features_.size(); ++f)
        if (instance_word_[f] != kNoWord)
            m.instances.push_back({instance_word_[f], instance_pose(static_cast<std::uint32_t>(f)),
                                   static_cast<std::uint32_t>(f)});
    return m;
}

Reconstruction AlphabetLearner::reconstruction() const {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order;
    order.reserve(occupied_);
    voxel_index_.for_each([&](std::uint64_t key, std::uint32_t slot) {
        if (!voxels_[slot].keys.empty()) order.emplace_back(key, slot);
    });
    std::sort(order.begin(), order.end());
    Reconstruction r;
    r.epsilon_m = epsilon_;
    r.points.reserve(order.size());
    r.word.reserve(order.size());
    for (const auto& [key, slot] : order) {
        r.points.push_back(voxels_[slot].rep);
        r.word.push_back(voxels_[slot].word);
    }
    return r;
}

std::size_t AlphabetLearner::covered_points() const {
    return static_cast<std::size_t>(
        std::count_if(q_.begin(), q_.end(), [](std::int64_t q) { return q > 0; }));
}

std::size_t AlphabetLearner::explained_points() const {
    if (occupied_ == 0) return 0;
    const double t = std::log(static_cast<double>(occupied_));
    return excess_.count_above(t);
}

}  // namespace recur3d
