// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "stages/model.hpp"
#include "stages/reconstruction.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// One feature's instance takes another word: `new_word`, or none (kNoWord: it is removed).
struct InstanceChange {
    std::uint32_t feature;   ///< feature index
    std::uint32_t new_word;  ///< word id; alphabet size = the candidate word; kNoWord = remove
};

/// The instances R̂ is made of (Eq. 2), as the voxel grid reads them: the word of each feature's
/// instance and its pose. A view: the owner (the learner) keeps the arrays alive and unchanged
/// while it is used.
struct InstanceSet {
    const Alphabet& alphabet;                  ///< the words
    const std::vector<Feature>& features;      ///< their frames place the instances by default
    std::span<const std::uint32_t> word;       ///< word of each feature's instance, kNoWord = none
    std::span<const Eigen::Isometry3d> poses;  ///< pose of each feature's instance; empty = frames

    /// Where feature f's instance is placed.
    const Eigen::Isometry3d& pose(std::uint32_t f) const {
        return poses.empty() ? features[f].T_world_feature : poses[f];
    }
};

/// R̂ as an ε-voxel grid that follows changes of the model (DESIGN.md stage 8, Eq. 3): each
/// occupied voxel keeps the contributor keys (feature, word point) of every word point in it, in
/// ascending order, and its representative is the point of the smallest key, so the grid equals
/// reconstruct() of the same model whatever the order of the changes. compute_delta gives what
/// a set of instance changes would do (the contributors that leave and join voxels, the new
/// representatives and the representatives that move) without changing the grid; apply commits
/// it. Knows nothing about the likelihood: the moves are its output.
class VoxelReconstruction {
private:
    /// How a delta is split into passes: the block orders that start passes 1.. (ascending;
    /// none: one pass) and, when there are several, each change's least and greatest block
    /// order, so that a pass visits only the changes that reach into it.
    struct PassPlan {
        std::vector<std::uint64_t> cuts;
        std::vector<std::pair<std::uint64_t, std::uint64_t>> reach;
        std::size_t passes() const { return cuts.size() + 1; }
        std::uint64_t lo(std::size_t k) const { return k == 0 ? 0 : cuts[k - 1]; }
        std::uint64_t hi(std::size_t k) const {
            return k < cuts.size() ? cuts[k] : ~std::uint64_t{0};
        }
    };

public:
    /// An empty grid of voxel size epsilon_m (metres, > 0). Moved representatives are reported
    /// in blocks of 2^b × 2^b × 2^b voxels, b the largest in 0..8 with 2^b·ε ≤ max_block_m (one
    /// ΔQ search per block). A delta of more than max_pass_entries word points (old and new
    /// words of its changes) is worked out in passes over ranges of voxels of about that many
    /// points each, so that its memory is bounded by the pass rather than by the change set;
    /// the result is the same whatever the bound.
    VoxelReconstruction(double epsilon_m = 1.0,
                        double max_block_m = 0.0,
                        std::size_t max_pass_entries = kDefaultPassEntries);

    /// Word points a pass of compute_delta and apply holds by default (24 bytes each, and at
    /// most 32 bytes a touched voxel): about 100 MB.
    static constexpr std::size_t kDefaultPassEntries = std::size_t{1} << 22;

    /// What a set of instance changes does to the grid; made by compute_delta, read by apply.
    class Delta {
    public:
        /// The representatives that leave, join or move, block by block.
        std::span<const RepresentativeMove> moves() const { return moves_; }
        /// Where each block of moves starts in moves(), then moves().size() (ascending).
        std::span<const std::size_t> block_starts() const { return block_starts_; }
        /// Change of M = |R̂|.
        std::int64_t size_change() const { return size_change_; }
        /// Whether the delta keeps the word points it moves (it was worked out in one pass);
        /// otherwise apply works them out again, pass by pass.
        bool kept() const { return plan_.passes() == 1; }

    private:
        friend class VoxelReconstruction;
        // A word point that leaves (add = false) or joins a voxel: 24 bytes. The voxel is
        // block_voxel(order) and the point's position is placed again from its key where it
        // is needed (one voxel's representative), instead of 24 more bytes for each of the
        // millions of entries of a candidate that takes over most features.
        struct Entry {
            std::uint64_t order;  // block_order(voxel): sorts voxels block by block
            std::uint64_t key;    // contributor_key(feature, word point)
            std::uint32_t word;
            bool add;
        };
        // One touched voxel: 32 bytes. Its entries are [begin, begin + removed) removed keys,
        // then `added` added keys; its new representative's position is the `to` of its move
        // (in moves(), in group order) when `changed`, else the voxel keeps its own.
        struct Group {
            std::size_t begin;
            std::uint32_t removed, added;
            std::uint32_t slot;      // kNoWord if the voxel does not exist yet
            std::uint32_t rep_word;  // the new representative's word, kNoWord if none is left
            bool changed;            // the representative leaves, joins or moves
        };
        static_assert(sizeof(Group) <= 32 && sizeof(Entry) <= 24);
        std::vector<Entry> entries_;
        // The groups as the parallel chunks made them, in voxel order: kept per chunk rather
        // than joined, so that no second copy of them is ever made.
        std::vector<std::vector<Group>> group_chunks_;
        std::vector<RepresentativeMove> moves_;
        std::vector<std::size_t> block_starts_{0};
        std::int64_t size_change_ = 0;
        std::size_t points_ = 0;  // the word points of the changes: apply checks its arguments
        PassPlan plan_;           // its passes: one (kept) or several, which apply works out again
    };

    /// The delta of `changes` (distinct features) applied to `instances`, the model the grid
    /// holds now; `candidate` is the word of id instances.alphabet.words.size(), if a change
    /// uses it. Parallel; the result does not depend on the thread count or the pass bound. The
    /// grid is unchanged.
    Delta compute_delta(std::span<const InstanceChange> changes,
                        const InstanceSet& instances,
                        const Word* candidate) const;
    /// Commits a delta that compute_delta made from the same changes, instances and candidate
    /// on the current grid: neither the grid nor `instances` may have changed since (the
    /// instances still hold the old words; the candidate may by now be in the alphabet, at its
    /// id, and then be null). A delta that did not keep its word points is worked out again,
    /// one pass at a time, each committed before the next. std::logic_error if the changes'
    /// word points are not the delta's.
    void apply(const Delta& delta,
               std::span<const InstanceChange> changes,
               const InstanceSet& instances,
               const Word* candidate);
    /// Rebuilds the grid from every word point of `instances`; returns the representatives
    /// (R̂, ascending voxel key).
    PointCloud rebuild(const InstanceSet& instances);

    /// M = |R̂|, the occupied voxels.
    std::size_t size() const { return occupied_; }
    /// ε, metres.
    double epsilon_m() const { return epsilon_; }
    /// R̂ in ascending voxel-key order (equal to reconstruct() of the same model).
    Reconstruction reconstruction() const;

private:
    /// An occupied voxel's contributors are one key, kept inline, or (a voxel that several word
    /// points share) a list in shared_keys_: most voxels hold one point when ε is below the
    /// words' spacing, and a vector each cost them 24 bytes and a heap block.
    struct Voxel {
        std::uint64_t key = 0;           // the only contributor, if shared == kNoWord
        Point3f rep = Point3f::Zero();   // the representative: the smallest key's point
        std::uint32_t word = kNoWord;    // the representative's word; kNoWord: the voxel is empty
        std::uint32_t shared = kNoWord;  // else the contributors are shared_keys_[shared]
    };
    static_assert(sizeof(Voxel) == 32);
    /// The contributors of v, ascending; front() is the representative's.
    std::span<const std::uint64_t> keys(const Voxel& v) const;
    /// Makes `keys` (ascending) the contributors of v; none empties it.
    void set_keys(Voxel& v, std::span<const std::uint64_t> keys);
    /// Open-addressing voxel key → slot map (std::unordered_map was a third of compute_delta).
    class VoxelMap {
    public:
        std::uint32_t find(std::uint64_t key) const;
        void insert(std::uint64_t key, std::uint32_t slot);
        /// Removes key if present (backward-shift deletion: no tombstones).
        void erase(std::uint64_t key);
        void clear();
        template <class F>
        void for_each(F&& f) const {
            for (std::size_t i = 0; i < keys_.size(); ++i)
                if (keys_[i] != kEmpty) f(keys_[i], slots_[i]);
        }

    private:
        static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // voxel keys use 63 bits
        std::vector<std::uint64_t> keys_;
        std::vector<std::uint32_t> slots_;
        std::size_t size_ = 0;
    };

    /// One pass of compute_delta: the word points with block_order in [lo, hi), sorted, their
    /// voxels' groups (per parallel chunk) and the representatives that leave, join or move,
    /// with their blocks (block_order >> 3b).
    struct Pass {
        std::vector<Delta::Entry> entries;
        std::vector<std::vector<Delta::Group>> group_chunks;
        std::vector<RepresentativeMove> moves;
        std::vector<std::uint64_t> move_blocks;
        std::int64_t size_change = 0;
    };
    /// The word points of the changes (old and new words).
    static std::size_t change_points(std::span<const InstanceChange> changes,
                                     const InstanceSet& instances,
                                     const Word* candidate);
    PassPlan plan_passes(std::span<const InstanceChange> changes,
                         const InstanceSet& instances,
                         const Word* candidate,
                         std::size_t points) const;
    /// Pass k of `plan`.
    Pass compute_pass(std::span<const InstanceChange> changes,
                      const InstanceSet& instances,
                      const Word* candidate,
                      const PassPlan& plan,
                      std::size_t k) const;
    /// Commits one pass's groups; `moves` are its moves, in group order.
    void apply_groups(std::span<const Delta::Entry> entries,
                      const std::vector<std::vector<Delta::Group>>& group_chunks,
                      std::span<const RepresentativeMove> moves);

    std::uint64_t block_order(std::uint64_t voxel) const;
    /// The inverse of block_order.
    std::uint64_t block_voxel(std::uint64_t order) const;

    double epsilon_ = 1.0;
    int block_bits_ = 0;  // blocks of 2^b ε-voxels per axis group the moves
    std::size_t max_pass_entries_ = kDefaultPassEntries;
    VoxelMap index_;  // the occupied voxels only: a voxel that empties leaves it
    std::vector<Voxel> voxels_;
    std::vector<std::uint32_t> free_slots_;  // slots of emptied voxels, reused by new ones
    std::vector<std::vector<std::uint64_t>> shared_keys_;  // the lists of shared voxels
    std::vector<std::uint32_t> free_shared_;               // unused lists, reused first
    std::size_t occupied_ = 0;                             // M = |R̂|
};

}  // namespace recur3d
