// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/voxel_reconstruction.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stages/cell_key.hpp"
#include "stages/hash.hpp"

namespace recur3d {
namespace {

std::uint32_t key_feature(std::uint64_t key) { return static_cast<std::uint32_t>(key >> 32); }
std::uint32_t key_point(std::uint64_t key) { return static_cast<std::uint32_t>(key & 0xffffffffU); }

const Word& word_of(const InstanceSet& instances, std::uint32_t id, const Word* candidate) {
    return id < instances.alphabet.words.size() ? instances.alphabet.words[id] : *candidate;
}

// A slot of `pool` for a new element: the last freed one, or a new one at the end.
template <class T>
std::uint32_t take_slot(std::vector<T>& pool, std::vector<std::uint32_t>& free) {
    if (free.empty()) {
        pool.emplace_back();
        return static_cast<std::uint32_t>(pool.size() - 1);
    }
    const std::uint32_t slot = free.back();
    free.pop_back();
    return slot;
}

// The words a change moves points of, in the order their points are emitted: the old word's
// (leaving), then the new word's (joining): f(word id, word, add).
template <class F>
void for_each_changed_word(const InstanceChange& ch,
                           const InstanceSet& instances,
                           const Word* candidate,
                           F&& f) {
    const std::uint32_t old_word = instances.word[ch.feature];
    if (old_word != kNoWord) f(old_word, instances.alphabet.words[old_word], false);
    if (ch.new_word != kNoWord) f(ch.new_word, word_of(instances, ch.new_word, candidate), true);
}

}  // namespace

std::uint32_t VoxelReconstruction::VoxelMap::find(std::uint64_t key) const {
    if (keys_.empty()) return kNoWord;
    const std::size_t mask = keys_.size() - 1;
    for (std::size_t i = mix64(key) & mask;; i = (i + 1) & mask) {
        if (keys_[i] == key) return slots_[i];
        if (keys_[i] == kEmpty) return kNoWord;
    }
}

void VoxelReconstruction::VoxelMap::insert(std::uint64_t key, std::uint32_t slot) {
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

void VoxelReconstruction::VoxelMap::erase(std::uint64_t key) {
    if (keys_.empty()) return;
    const std::size_t mask = keys_.size() - 1;
    std::size_t i = mix64(key) & mask;
    while (keys_[i] != key) {
        if (keys_[i] == kEmpty) return;
        i = (i + 1) & mask;
    }
    // Every later key of the run whose home is not cyclically in (i, j] moves into the hole.
    for (std::size_t j = (i + 1) & mask; keys_[j] != kEmpty; j = (j + 1) & mask) {
        const std::size_t home = mix64(keys_[j]) & mask;
        const bool stays = i <= j ? (i < home && home <= j) : (i < home || home <= j);
        if (stays) continue;
        keys_[i] = keys_[j];
        slots_[i] = slots_[j];
        i = j;
    }
    keys_[i] = kEmpty;
    slots_[i] = kNoWord;
    --size_;
}

void VoxelReconstruction::VoxelMap::clear() {
    keys_.clear();
    slots_.clear();
    size_ = 0;
}

VoxelReconstruction::VoxelReconstruction(double epsilon_m,
                                         double max_block_m,
                                         std::size_t max_pass_entries)
    : epsilon_(epsilon_m), max_pass_entries_(std::max<std::size_t>(1, max_pass_entries)) {
    while (block_bits_ < 8 && std::ldexp(epsilon_, block_bits_ + 1) <= max_block_m) ++block_bits_;
}

// The voxel key (x, y, z with 21 bits each) with its bits regrouped as (x, y, z >> b)(x, y, z low b
// bits): a bijection, so sorting by it keeps each voxel's entries together and puts the voxels of
// one block of 2^b × 2^b × 2^b next to each other.
std::uint64_t VoxelReconstruction::block_order(std::uint64_t voxel) const {
    const int b = block_bits_;
    const std::uint64_t axis = (std::uint64_t{1} << kCellAxisBits) - 1;
    const std::uint64_t low = (std::uint64_t{1} << b) - 1;
    const std::uint64_t x = (voxel >> (2 * kCellAxisBits)) & axis;
    const std::uint64_t y = (voxel >> kCellAxisBits) & axis, z = voxel & axis;
    const int hb = kCellAxisBits - b;
    const std::uint64_t high = (((x >> b) << hb | (y >> b)) << hb) | (z >> b);
    return (high << (3 * b)) | ((x & low) << (2 * b)) | ((y & low) << b) | (z & low);
}

std::uint64_t VoxelReconstruction::block_voxel(std::uint64_t order) const {
    const int b = block_bits_;
    const int hb = kCellAxisBits - b;
    const std::uint64_t low = (std::uint64_t{1} << b) - 1;
    const std::uint64_t high_mask = (std::uint64_t{1} << hb) - 1;
    const std::uint64_t high = order >> (3 * b);
    const std::uint64_t x = ((high >> (2 * hb)) << b) | ((order >> (2 * b)) & low);
    const std::uint64_t y = (((high >> hb) & high_mask) << b) | ((order >> b) & low);
    const std::uint64_t z = ((high & high_mask) << b) | (order & low);
    return (x << (2 * kCellAxisBits)) | (y << kCellAxisBits) | z;
}

std::span<const std::uint64_t> VoxelReconstruction::keys(const Voxel& v) const {
    if (v.shared != kNoWord) return shared_keys_[v.shared];
    if (v.word == kNoWord) return {};
    return {&v.key, 1};
}

void VoxelReconstruction::set_keys(Voxel& v, std::span<const std::uint64_t> keys) {
    if (keys.size() >= 2) {
        if (v.shared == kNoWord) {
            v.shared = take_slot(shared_keys_, free_shared_);
        }
        shared_keys_[v.shared].assign(keys.begin(), keys.end());
        return;
    }
    if (v.shared != kNoWord) {  // the list is freed, not kept for reuse with its capacity
        std::vector<std::uint64_t>().swap(shared_keys_[v.shared]);
        free_shared_.push_back(v.shared);
        v.shared = kNoWord;
    }
    v.key = keys.empty() ? 0 : keys.front();
}

std::size_t VoxelReconstruction::change_points(std::span<const InstanceChange> changes,
                                               const InstanceSet& instances,
                                               const Word* candidate) {
    std::size_t n = 0;
    for (const InstanceChange& ch : changes)
        for_each_changed_word(ch, instances, candidate,
                              [&](std::uint32_t, const Word& w, bool) { n += w.points.size(); });
    return n;
}

VoxelReconstruction::PassPlan VoxelReconstruction::plan_passes(
    std::span<const InstanceChange> changes,
    const InstanceSet& instances,
    const Word* candidate,
    std::size_t points) const {
    PassPlan plan;
    if (points <= max_pass_entries_) return plan;
    // Cut at quantiles of a sample of the points' block orders: every s-th point in emission
    // order (change by change), so the cuts do not depend on the thread count.
    const std::size_t passes = (points + max_pass_entries_ - 1) / max_pass_entries_;
    const std::size_t step = std::max<std::size_t>(1, points / (64 * passes));
    std::vector<std::size_t> offset(changes.size() + 1, 0);
    for (std::size_t c = 0; c < changes.size(); ++c)
        offset[c + 1] = offset[c] + change_points(changes.subspan(c, 1), instances, candidate);
    std::vector<std::uint64_t> sample((points + step - 1) / step);
    plan.reach.assign(changes.size(), {~std::uint64_t{0}, 0});
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, changes.size(), 16),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t c = r.begin(); c != r.end(); ++c) {
                const Eigen::Isometry3d& T = instances.pose(changes[c].feature);
                auto& reach = plan.reach[c];  // (least, greatest)
                std::size_t e = offset[c];
                for_each_changed_word(
                    changes[c], instances, candidate, [&](std::uint32_t, const Word& w, bool) {
                        for (std::size_t p = 0; p < w.points.size(); ++p, ++e) {
                            const std::uint64_t order =
                                block_order(voxel_key(place(T, w.points[p]), epsilon_));
                            reach.first = std::min(reach.first, order);
                            reach.second = std::max(reach.second, order);
                            if (e % step == 0) sample[e / step] = order;
                        }
                    });
            }
        });
    std::sort(sample.begin(), sample.end());
    for (std::size_t k = 1; k < passes; ++k) {
        const std::uint64_t cut = sample[k * sample.size() / passes];
        if (cut > 0 && (plan.cuts.empty() || cut > plan.cuts.back())) plan.cuts.push_back(cut);
    }
    if (plan.cuts.empty()) plan.reach.clear();
    return plan;
}

VoxelReconstruction::Pass VoxelReconstruction::compute_pass(std::span<const InstanceChange> changes,
                                                            const InstanceSet& instances,
                                                            const Word* candidate,
                                                            const PassPlan& plan,
                                                            std::size_t k) const {
    using Entry = Delta::Entry;
    using Group = Delta::Group;
    Pass pass;
    const std::uint64_t lo = plan.lo(k), hi = plan.hi(k);
    // 1. The word points that leave and join voxels of the pass, gathered per fixed run of
    // changes and joined; their order is of no account (the sort below is total).
    constexpr std::size_t kRun = 64;
    const std::size_t n_runs = (changes.size() + kRun - 1) / kRun;
    std::vector<std::vector<Entry>> runs(n_runs);
    tbb::parallel_for(std::size_t{0}, n_runs, [&](std::size_t run) {
        std::vector<Entry>& out = runs[run];
        const std::size_t end = std::min(changes.size(), (run + 1) * kRun);
        if (plan.reach.empty())  // one pass: every point of the run is in it
            out.reserve(
                change_points(changes.subspan(run * kRun, end - run * kRun), instances, candidate));
        for (std::size_t c = run * kRun; c < end; ++c) {
            if (!plan.reach.empty() && (plan.reach[c].second < lo || plan.reach[c].first >= hi))
                continue;  // none of its points is in this pass
            const InstanceChange& ch = changes[c];
            const Eigen::Isometry3d& T = instances.pose(ch.feature);
            for_each_changed_word(
                ch, instances, candidate, [&](std::uint32_t word_id, const Word& w, bool add) {
                    for (std::size_t p = 0; p < w.points.size(); ++p) {
                        const std::uint64_t order =
                            block_order(voxel_key(place(T, w.points[p]), epsilon_));
                        if (order < lo || order >= hi) continue;
                        out.push_back({order,
                                       contributor_key(ch.feature, static_cast<std::uint32_t>(p)),
                                       word_id, add});
                    }
                });
        }
    });
    if (n_runs == 1) {
        pass.entries = std::move(runs.front());
    } else {
        std::vector<std::size_t> at(n_runs + 1, 0);
        for (std::size_t run = 0; run < n_runs; ++run) at[run + 1] = at[run] + runs[run].size();
        pass.entries.resize(at.back());
        tbb::parallel_for(std::size_t{0}, n_runs, [&](std::size_t run) {
            std::copy(runs[run].begin(), runs[run].end(),
                      pass.entries.begin() + static_cast<std::ptrdiff_t>(at[run]));
            std::vector<Entry>().swap(runs[run]);
        });
    }
    // A total order, so the parallel sort gives the same sequence whatever the thread count.
    tbb::parallel_sort(pass.entries.begin(), pass.entries.end(),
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
    const std::vector<Entry>& entries = pass.entries;
    std::vector<std::size_t> cuts{0};
    const std::size_t n_entries = entries.size();
    const std::size_t chunk = std::max<std::size_t>(4096, n_entries / 64 + 1);
    while (cuts.back() < n_entries) {
        std::size_t c = std::min(n_entries, cuts.back() + chunk);
        while (c < n_entries && entries[c].order == entries[c - 1].order) ++c;
        cuts.push_back(c);
    }
    const std::size_t n_chunks = cuts.size() - 1;
    std::vector<std::vector<Group>> chunk_groups(n_chunks);
    std::vector<std::vector<Moved>> chunk_moved(n_chunks);
    std::vector<std::int64_t> chunk_dm(n_chunks, 0);
    tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t ci) {
        auto& groups = chunk_groups[ci];
        auto& moved = chunk_moved[ci];
        for (std::size_t b = cuts[ci]; b < cuts[ci + 1];) {
            std::size_t e = b;
            while (e < cuts[ci + 1] && entries[e].order == entries[b].order) ++e;
            std::size_t mid = b;
            while (mid < e && !entries[mid].add) ++mid;
            const std::uint32_t slot = index_.find(block_voxel(entries[b].order));
            struct {
                bool has_rep = false;
                std::uint64_t rep_key = 0;
                Point3f rep_position = Point3f::Zero();
                std::uint32_t rep_word = kNoWord;  // stays kNoWord without a representative
            } g;
            const Voxel* vox = slot != kNoWord ? &voxels_[slot] : nullptr;
            const std::span<const std::uint64_t> old_keys =
                vox != nullptr ? keys(*vox) : std::span<const std::uint64_t>{};
            // The first old key that is not removed (both lists ascending).
            std::size_t oi = 0;
            std::size_t ri = b;
            while (oi < old_keys.size()) {
                while (ri < mid && entries[ri].key < old_keys[oi]) ++ri;
                if (ri < mid && entries[ri].key == old_keys[oi]) {
                    ++oi;
                    ++ri;
                } else {
                    break;
                }
            }
            bool from_add = false;
            if (oi < old_keys.size() && (mid == e || old_keys[oi] < entries[mid].key)) {
                g.has_rep = true;
                g.rep_key = old_keys[oi];
                if (oi == 0) {
                    g.rep_position = vox->rep;
                    g.rep_word = vox->word;
                } else {  // an unchanged feature's point becomes the representative
                    const std::uint32_t f = key_feature(g.rep_key);
                    g.rep_word = instances.word[f];
                    g.rep_position =
                        place(instances.pose(f),
                              instances.alphabet.words[g.rep_word].points[key_point(g.rep_key)]);
                }
            } else if (mid < e) {
                g.has_rep = true;
                from_add = true;
                g.rep_key = entries[mid].key;
                g.rep_word = entries[mid].word;
                // Placed as the first step placed it: the same position, bit for bit.
                g.rep_position =
                    place(instances.pose(key_feature(g.rep_key)),
                          word_of(instances, g.rep_word, candidate).points[key_point(g.rep_key)]);
            }
            const bool old_has = !old_keys.empty();
            // A representative taken from the added points may sit elsewhere even with the old
            // key (same feature, new word), so it always counts as moved.
            const bool changed =
                old_has != g.has_rep || (old_has && (old_keys.front() != g.rep_key || from_add));
            if (changed)
                moved.push_back(
                    {{old_has ? vox->rep : Point3f::Zero(), g.rep_position, old_has, g.has_rep},
                     entries[b].order >> (3 * block_bits_)});
            chunk_dm[ci] += (g.has_rep ? 1 : 0) - (old_has ? 1 : 0);
            groups.push_back({b, static_cast<std::uint32_t>(mid - b),
                              static_cast<std::uint32_t>(e - mid), slot, g.rep_word, changed});
            b = e;
        }
    });
    // The moves joined with an exact reservation, each chunk freed once copied, so the peak is
    // not twice the moves of a pass that touches most voxels; the groups stay in their chunks.
    std::size_t n_moved = 0;
    for (std::size_t ci = 0; ci < n_chunks; ++ci) n_moved += chunk_moved[ci].size();
    pass.moves.reserve(n_moved);
    pass.move_blocks.reserve(n_moved);
    for (std::size_t ci = 0; ci < n_chunks; ++ci) {
        for (const Moved& m : chunk_moved[ci]) {
            pass.moves.push_back(m.move);
            pass.move_blocks.push_back(m.block);
        }
        std::vector<Moved>().swap(chunk_moved[ci]);
        pass.size_change += chunk_dm[ci];
    }
    pass.group_chunks = std::move(chunk_groups);
    return pass;
}

VoxelReconstruction::Delta VoxelReconstruction::compute_delta(
    std::span<const InstanceChange> changes,
    const InstanceSet& instances,
    const Word* candidate) const {
    Delta delta;
    delta.points_ = change_points(changes, instances, candidate);
    delta.plan_ = plan_passes(changes, instances, candidate, delta.points_);
    const PassPlan& plan = delta.plan_;
    // The moves of one block are contiguous (the sort order, and the passes cover ascending
    // ranges of it), so the blocks are the runs of equal block over all passes.
    std::uint64_t last_block = 0;
    for (std::size_t k = 0; k < plan.passes(); ++k) {
        Pass pass = compute_pass(changes, instances, candidate, plan, k);
        if (delta.kept()) {
            delta.moves_ = std::move(pass.moves);
            delta.entries_ = std::move(pass.entries);
            delta.group_chunks_ = std::move(pass.group_chunks);
        } else {
            delta.moves_.insert(delta.moves_.end(), pass.moves.begin(), pass.moves.end());
        }
        const std::size_t first = delta.moves_.size() - pass.move_blocks.size();
        for (std::size_t m = 0; m < pass.move_blocks.size(); ++m) {
            if (first + m > 0 && pass.move_blocks[m] != last_block)
                delta.block_starts_.push_back(first + m);
            last_block = pass.move_blocks[m];
        }
        delta.size_change_ += pass.size_change;
    }
    if (!delta.moves_.empty()) delta.block_starts_.push_back(delta.moves_.size());
    return delta;
}

void VoxelReconstruction::apply(const Delta& delta,
                                std::span<const InstanceChange> changes,
                                const InstanceSet& instances,
                                const Word* candidate) {
    if (change_points(changes, instances, candidate) != delta.points_)
        throw std::logic_error(
            "VoxelReconstruction::apply: the changes are not those of the delta");
    if (delta.kept()) {
        apply_groups(delta.entries_, delta.group_chunks_, delta.moves_);
    } else {
        // Pass by pass, each committed before the next is worked out: the passes' voxels are
        // disjoint, so a pass reads nothing that an earlier one changed. The plan is the
        // delta's: it depends on where the changes place their points, not on the grid.
        for (std::size_t k = 0; k < delta.plan_.passes(); ++k) {
            const Pass pass = compute_pass(changes, instances, candidate, delta.plan_, k);
            apply_groups(pass.entries, pass.group_chunks, pass.moves);
        }
    }
    occupied_ = static_cast<std::size_t>(static_cast<std::int64_t>(occupied_) + delta.size_change_);
}

void VoxelReconstruction::apply_groups(std::span<const Delta::Entry> entries,
                                       const std::vector<std::vector<Delta::Group>>& group_chunks,
                                       std::span<const RepresentativeMove> moves) {
    std::size_t next_move = 0;        // the moves are in group order, one for each changed group
    std::vector<std::uint64_t> kept;  // one voxel's new contributors, reused
    for (const std::vector<Delta::Group>& chunk : group_chunks)
        for (const Delta::Group& g : chunk) {
            std::uint32_t slot = g.slot;
            const auto voxel = [&] { return block_voxel(entries[g.begin].order); };
            if (slot == kNoWord) {
                slot = take_slot(voxels_, free_slots_);
                index_.insert(voxel(), slot);
            }
            Voxel& v = voxels_[slot];
            const std::size_t mid = g.begin + g.removed;
            const std::size_t end = mid + g.added;
            const std::span<const std::uint64_t> old_keys = keys(v);
            if (old_keys.size() == g.removed && g.added == 0) {  // the voxel empties
                set_keys(v, {});
                v.rep = Point3f::Zero();
                v.word = kNoWord;
                if (g.changed) ++next_move;
                index_.erase(voxel());
                free_slots_.push_back(slot);
                continue;
            }
            kept.clear();
            std::size_t ri = g.begin;
            for (std::uint64_t k : old_keys) {  // old keys minus the removed ones (both ascending)
                while (ri < mid && entries[ri].key < k) ++ri;
                if (ri < mid && entries[ri].key == k) {
                    ++ri;
                    continue;
                }
                kept.push_back(k);
            }
            const std::size_t n_kept = kept.size();
            for (std::size_t a = mid; a < end; ++a) kept.push_back(entries[a].key);
            std::inplace_merge(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(n_kept),
                               kept.end());
            set_keys(v, kept);
            if (g.changed) v.rep = moves[next_move++].to;
            v.word = g.rep_word;
        }
}

PointCloud VoxelReconstruction::rebuild(const InstanceSet& instances) {
    struct Item {
        std::uint64_t voxel;
        std::uint64_t key;
    };
    std::vector<Item> items;
    for (std::size_t f = 0; f < instances.word.size(); ++f) {
        const std::uint32_t w = instances.word[f];
        if (w == kNoWord) continue;
        const auto& pts = instances.alphabet.words[w].points;
        for (std::size_t p = 0; p < pts.size(); ++p)
            items.push_back(
                {voxel_key(place(instances.pose(static_cast<std::uint32_t>(f)), pts[p]), epsilon_),
                 contributor_key(static_cast<std::uint32_t>(f), static_cast<std::uint32_t>(p))});
    }
    tbb::parallel_sort(items.begin(), items.end(), [](const Item& x, const Item& y) {
        return x.voxel != y.voxel ? x.voxel < y.voxel : x.key < y.key;
    });
    index_.clear();
    voxels_.clear();
    free_slots_.clear();
    shared_keys_.clear();
    free_shared_.clear();
    PointCloud reps;
    std::vector<std::uint64_t> contributors;
    for (std::size_t b = 0; b < items.size();) {
        Voxel v;
        std::size_t e = b;
        contributors.clear();
        while (e < items.size() && items[e].voxel == items[b].voxel)
            contributors.push_back(items[e++].key);
        set_keys(v, contributors);
        const std::uint32_t f = key_feature(contributors.front());
        v.word = instances.word[f];
        v.rep = place(instances.pose(f),
                      instances.alphabet.words[v.word].points[key_point(contributors.front())]);
        reps.push_back(v.rep);
        index_.insert(items[b].voxel, static_cast<std::uint32_t>(voxels_.size()));
        voxels_.push_back(std::move(v));
        b = e;
    }
    occupied_ = voxels_.size();
    return reps;
}

Reconstruction VoxelReconstruction::reconstruction() const {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order;
    order.reserve(occupied_);
    index_.for_each([&](std::uint64_t key, std::uint32_t slot) {
        if (voxels_[slot].word != kNoWord) order.emplace_back(key, slot);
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

}  // namespace recur3d
