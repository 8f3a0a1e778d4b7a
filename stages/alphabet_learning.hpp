// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include "stages/data_cloud.hpp"
#include "stages/excess_table.hpp"
#include "stages/learning_records.hpp"
#include "stages/likelihood.hpp"
#include "stages/model.hpp"
#include "stages/reconstruction.hpp"
#include "stages/sigma_bands.hpp"
#include "stages/types.hpp"
#include "stages/voxel_reconstruction.hpp"
#include "stages/word_extraction.hpp"

namespace recur3d {

/// The learning loop (sec. III, DESIGN.md stage 10).
struct LearningConfig {
    /// Candidates evaluated (in parallel) per round; the best is accepted if it lowers the
    /// criterion. 1 = exactly the paper; >= 1.
    std::size_t candidates_per_round = 1;
    std::size_t max_candidates = 500;  ///< stop after this many candidates (paper: 500); >= 1
    std::size_t patience = 0;  ///< stop after this many non-improving candidates in a row; 0 = off
    /// Candidates are drawn only from features with at least this support (points of their
    /// scan within δ), so no word is a prototype of 1–4 points; every feature still gets its
    /// best word. 0 = any feature (the paper).
    std::size_t min_candidate_support = 0;

    template <class V>
    void visit(V& v) {
        v("candidates_per_round", candidates_per_round);
        v("max_candidates", max_candidates);
        v("patience", patience);
        v("min_candidate_support", min_candidate_support);
    }
    void validate() const {
        if (candidates_per_round < 1)
            throw std::invalid_argument("candidates_per_round must be >= 1");
        if (max_candidates < 1) throw std::invalid_argument("max_candidates must be >= 1");
    }
};

/// Everything the learner needs besides data and features.
struct LearnerSettings {
    double delta_m = 0.10;        ///< word radius δ, metres (the features' δ); > 0
    double epsilon_m = 0.0;       ///< ε-voxel size of R̂, metres; 0 = default_epsilon(δ, σ)
    WordConfig words;             ///< word extraction
    ModelConfig model;            ///< model construction
    LikelihoodConfig likelihood;  ///< σ, floor and criterion
};

/// The learning state machine over its parts (sec. III, docs/learning.md): learning (evaluate /
/// accept candidates) → optional pose refinement (set_instance_poses) → instance reduction
/// (evaluate_removal / remove_instance); once refined or reduced it accepts no more candidates.
/// It holds the alphabet A, the assignment (best word per feature) and the model, R̂ as a
/// VoxelReconstruction, the σ-band index (SigmaBands), the fixed-point weight sum Q_i of every
/// data point and the sorted excesses u_i that give ln L for any M in O(log N). Evaluates
/// A ∪ {c} incrementally: only features whose best word becomes c change instance, only the
/// voxels their points fall in can change representative, only data points within window·σ_i
/// of a moved representative change Q_i. Q is exact (integer), so incremental and full results
/// agree bit for bit in Q and R̂ and to rounding (~1e-15 relative) in ln L.
/// Keeps a reference to `features`: it must outlive the learner, unchanged.
class AlphabetLearner {
public:
    /// Starts from the empty alphabet, or from `initial` (encoding with a known alphabet).
    AlphabetLearner(const Dataset& data,
                    const std::vector<Feature>& features,
                    const LearnerSettings& settings,
                    const Alphabet* initial = nullptr);

    /// The criterion of the current state (the same formula evaluate() uses).
    BicTerms current() const;

    // Learning.
    /// BIC terms of A ∪ {c} for each candidate feature c, slot i for candidate i; parallel over
    /// candidates, state unchanged. Throws std::logic_error after instance removals or
    /// set_instance_poses.
    std::vector<BicTerms> evaluate(std::span<const std::uint32_t> candidate_features) const;
    /// The same for one candidate by full recomputation (assign_words, reconstruct,
    /// neighbour_weights): the slow reference for tests and the benchmark.
    BicTerms evaluate_from_scratch(std::uint32_t candidate_feature) const;
    /// Adds the word of feature c to the alphabet and updates the state; returns current().
    BicTerms accept(std::uint32_t candidate_feature);
    /// Rebuilds assignment, R̂, Q and the excess table from scratch and returns the terms
    /// computed by the independent full path (kd-tree weights, deterministic reduction).
    BicTerms full_recompute();

    // Pose refinement.
    /// Places every instance at poses[f] instead of its feature's frame (one pose per feature,
    /// those without an instance ignored) and rebuilds the state; returns current(). After this
    /// the learner accepts no more candidates: a candidate's word would need its own fitted poses.
    BicTerms set_instance_poses(std::vector<Eigen::Isometry3d> poses);

    // Instance reduction.
    /// What removing the instance of `feature` would give (state unchanged).
    struct RemovalEffect {
        double log_likelihood = 0.0;          ///< ln L after removal, M updated
        double log_likelihood_fixed_m = 0.0;  ///< ln L after removal with M held at its value now
        std::size_t reconstruction_size = 0;  ///< M after removal
        BicTerms terms;                       ///< the criterion after removal, M updated
    };
    /// Requires instance_word(feature) != kNoWord.
    RemovalEffect evaluate_removal(std::uint32_t feature) const;
    /// Removes the instance of `feature` from the model (the alphabet stays); returns current().
    BicTerms remove_instance(std::uint32_t feature);

    // Read-only views of the state.
    /// Word of feature f's instance, kNoWord if it has none.
    std::uint32_t instance_word(std::uint32_t feature) const { return instance_word_[feature]; }
    /// The alphabet A.
    const Alphabet& alphabet() const { return alphabet_; }
    /// Features whose words were accepted, in order (replaying them rebuilds the state).
    const std::vector<std::uint32_t>& accepted_features() const { return accepted_; }
    /// The model: one instance per feature with an instance, in feature order.
    Model model() const;
    /// R̂ in ascending voxel-key order (equal to reconstruct(alphabet(), model(), epsilon_m())).
    Reconstruction reconstruction() const { return grid_.reconstruction(); }
    /// ε used for R̂, metres.
    double epsilon_m() const { return grid_.epsilon_m(); }
    /// Q_i of every data point (fixed point, 2^−40 units).
    std::span<const std::int64_t> weights() const { return q_; }
    /// How many data points R̂ reaches.
    struct Coverage {
        std::size_t covered = 0;    ///< data points with some R̂ point within window·σ_i
        std::size_t explained = 0;  ///< data points whose P(d_i|R̂) is above the floor
    };
    /// The coverage of the current state (for the reduction report).
    Coverage coverage() const;

    /// The criterion the learner optimises.
    Criterion criterion() const { return settings_.likelihood.criterion; }

    // The inputs, as the learner holds them.
    /// The data set's points.
    const DataCloud& cloud() const { return cloud_; }
    /// σ_i of every data point (DataCloud order).
    std::span<const double> sigmas() const { return sigmas_; }
    /// The features the learner was built on.
    const std::vector<Feature>& features() const { return features_; }

private:
    struct Delta {
        std::vector<InstanceChange> changes;
        VoxelReconstruction::Delta voxels;
        std::vector<std::pair<std::uint32_t, std::int64_t>> dq;  // (data point, ΔQ ≠ 0)
        std::int64_t delta_instances = 0;
    };

    InstanceSet instances() const { return {alphabet_, features_, instance_word_, poses_}; }
    /// M after a delta.
    std::size_t size_after(const Delta& d) const {
        return static_cast<std::size_t>(static_cast<std::int64_t>(grid_.size()) +
                                        d.voxels.size_change());
    }
    Delta compute_delta(std::vector<InstanceChange> changes, const Word* candidate) const;
    double log_likelihood_at(std::size_t m,
                             std::span<const std::pair<std::uint32_t, std::int64_t>> dq) const;
    Word make_word(std::uint32_t feature) const;
    /// Bytes criterion: whether the instance of word `w` at feature f explains more data points
    /// (within window·σ_i of its placed points, whatever else covers them) than an instance
    /// costs, bits_per_instance / bits_per_point. Always true for the other criteria.
    bool instance_pays(std::uint32_t feature, const Word& w) const;
    /// The criterion after a delta.
    BicTerms terms_after(const Delta& delta, std::size_t word_points, std::int64_t index) const;
    std::vector<InstanceChange> candidate_changes(const Word& word,
                                                  std::vector<double>* distances) const;
    void apply(const Delta& delta);
    void rebuild_excess_table();
    void update_excess_table(std::span<const std::pair<std::uint32_t, std::int64_t>> dq,
                             std::span<const std::int64_t> old_q);
    /// Throws std::logic_error once instances were removed or poses refined: no more candidates.
    void require_still_learning() const;

    // Inputs.
    const std::vector<Feature>& features_;
    LearnerSettings settings_;
    DataCloud cloud_;
    std::vector<double> sigmas_;
    LikelihoodConstants constants_;
    SigmaBands bands_;

    // The alphabet and the assignment (best word per feature).
    Alphabet alphabet_;
    std::vector<std::uint32_t> accepted_;
    std::size_t word_points_ = 0;
    std::vector<std::uint32_t> best_word_;
    std::vector<double> best_d2_;

    // The model: the instance of each feature, removals and poses.
    std::vector<std::uint32_t> instance_word_;
    std::vector<std::uint8_t> removed_;
    bool any_removed_ = false;
    std::vector<Eigen::Isometry3d> poses_;  // empty: every instance at its feature's frame
    std::size_t instances_ = 0;

    // R̂ and the likelihood state.
    VoxelReconstruction grid_;
    std::vector<std::int64_t> q_;
    std::size_t covered_ = 0;  // data points with Q_i > 0
    ExcessTable excess_;       // u_i = ln Q_i + c0 of the points with Q_i > 0
};

/// Called after every round (and for round 0) with the record and the learner.
using RoundCallback = std::function<void(const RoundRecord&, const AlphabetLearner&)>;

/// Runs rounds over `candidate_sequence` (feature indices, drawn by the caller) from
/// `progress.candidates_done` on: each round evaluates the next candidates_per_round candidates
/// and accepts the one of lowest BIC (ties to the earlier) if it lowers the current BIC. Stops at
/// max_candidates, at the end of the sequence, or when patience is reached (a round without
/// acceptance adds its candidate count to the failures; an accepting round resets them to 0).
/// Returns the records of this call.
std::vector<RoundRecord> learn_alphabet(AlphabetLearner& learner,
                                        std::span<const std::uint32_t> candidate_sequence,
                                        const LearningConfig& config,
                                        const RoundCallback& on_round = {},
                                        const LearningProgress& progress = {});

}  // namespace recur3d
