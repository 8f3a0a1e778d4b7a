// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The learning pipeline as a oneTBB flow graph. Every node body is one call into stages/ or
// io/; the `// Connect nodes` block at the end of GraphRun::run draws the graph:
//
//   scans → limiter → features (per scan, unlimited) → sequencer → collect ─┐
//        ↑______________ decrement ___________________________________/ │
//   setup → sampler ⇄ (evaluate → accept) ; sampler → refine → reduce → finish
#include <tbb/flow_graph.h>

#include <chrono>
#include <memory>
#include <optional>

#include "pipeline/progress.hpp"
#include "pipeline/run.hpp"

namespace recur3d::pipeline {
namespace {

namespace flow = tbb::flow;
using Clock = std::chrono::steady_clock;

struct ScanMsg {
    std::size_t index = 0;
};
struct FeaturesMsg {
    std::size_t index = 0;
    std::shared_ptr<const ScanFeatures> features;  // bulky payloads travel as shared_ptr
};
struct RoundMsg {
    std::size_t round = 0;
};
struct BatchMsg {
    std::vector<std::uint32_t> candidates;
};
struct EvaluatedMsg {
    std::vector<BicTerms> terms;
};
struct DoneMsg {};

/// The state of one run, owned by run_graph (never static inside a node body).
class GraphRun {
public:
    GraphRun(const Dataset& data, const PipelineConfig& config, const RunOptions& options)
        : data_(data), config_(config), options_(options), per_scan_(data.scans.size()) {}

    RunResult run() {
        flow::graph g;
        std::size_t next_scan = 0;
        const auto t_start = Clock::now();

        // Nodes, in data-flow order.
        flow::input_node<ScanMsg> scans(g, [&](tbb::flow_control& fc) -> ScanMsg {
            if (next_scan == data_.scans.size()) {
                fc.stop();
                return {};
            }
            return ScanMsg{next_scan++};
        });
        // Scans in flight at once (run.scans_in_flight) bound the memory of range images.
        flow::limiter_node<ScanMsg> limiter(g, config_.run.scans_in_flight);
        flow::function_node<ScanMsg, FeaturesMsg> features(
            g, flow::unlimited, [&](const ScanMsg& m) {
                return FeaturesMsg{m.index,
                                   std::make_shared<const ScanFeatures>(extract_scan_features(
                                       data_.scans[m.index], static_cast<std::uint32_t>(m.index),
                                       config_.features))};
            });
        flow::sequencer_node<FeaturesMsg> sequencer(g,
                                                    [](const FeaturesMsg& m) { return m.index; });
        using CollectNode =
            flow::multifunction_node<FeaturesMsg, std::tuple<flow::continue_msg, DoneMsg>>;
        CollectNode collect(
            g, flow::serial, [&](const FeaturesMsg& m, CollectNode::output_ports_type& out) {
                per_scan_[m.index] = m.features;
                std::get<0>(out).try_put(flow::continue_msg{});  // frees a limiter slot
                if (m.index + 1 == data_.scans.size()) std::get<1>(out).try_put(DoneMsg{});
            });
        flow::function_node<DoneMsg, RoundMsg> setup(g, flow::serial, [&](const DoneMsg&) {
            setup_learning(t_start);
            return RoundMsg{0};
        });
        using SamplerNode = flow::multifunction_node<RoundMsg, std::tuple<BatchMsg, DoneMsg>>;
        SamplerNode sampler(
            g, flow::serial, [&](const RoundMsg&, SamplerNode::output_ports_type& out) {
                if (session_ && !session_->finished()) {
                    const auto batch = session_->next_batch();
                    std::get<0>(out).try_put(BatchMsg{{batch.begin(), batch.end()}});
                } else {
                    detail::add_timing(result_, options_.fixed_alphabet ? "model" : "learning",
                                       seconds_since(t_learning_));
                    std::get<1>(out).try_put(DoneMsg{});
                }
            });
        // One node whose body runs tbb::parallel_for over the round's candidates (slot i for
        // candidate i), so the result does not depend on the thread count.
        flow::function_node<BatchMsg, EvaluatedMsg> evaluate(
            g, flow::serial, [&](const BatchMsg& b) {
                return EvaluatedMsg{options_.evaluate_round
                                        ? options_.evaluate_round(*learner_, b.candidates)
                                        : learner_->evaluate(b.candidates)};
            });
        flow::function_node<EvaluatedMsg, RoundMsg> accept(g, flow::serial,
                                                           [&](const EvaluatedMsg& e) {
                                                               session_->complete(e.terms);
                                                               return RoundMsg{};
                                                           });
        flow::function_node<DoneMsg, DoneMsg> refine(g, flow::serial, [&](const DoneMsg& d) {
            detail::refine(*learner_, config_, result_);
            return d;
        });
        flow::function_node<DoneMsg, DoneMsg> reduce(g, flow::serial, [&](const DoneMsg& d) {
            detail::reduce(*learner_, config_, options_, result_);
            return d;
        });
        flow::function_node<DoneMsg> finish(g, flow::serial, [&](const DoneMsg&) {
            detail::finish(*learner_, data_, config_, options_,
                           session_ ? session_->take_history() : std::vector<RoundRecord>{},
                           result_);
        });

        // Connect nodes
        flow::make_edge(scans, limiter);
        flow::make_edge(limiter, features);
        flow::make_edge(features, sequencer);
        flow::make_edge(sequencer, collect);
        flow::make_edge(flow::output_port<0>(collect), limiter.decrementer());
        flow::make_edge(flow::output_port<1>(collect), setup);
        flow::make_edge(setup, sampler);
        flow::make_edge(flow::output_port<0>(sampler), evaluate);
        flow::make_edge(evaluate, accept);
        flow::make_edge(accept, sampler);
        flow::make_edge(flow::output_port<1>(sampler), refine);
        flow::make_edge(refine, reduce);
        flow::make_edge(reduce, finish);

        if (data_.scans.empty()) throw std::invalid_argument("the data set has no scans");
        scans.activate();
        g.wait_for_all();  // rethrows an exception that escaped a node body
        return std::move(result_);
    }

private:
    void setup_learning(Clock::time_point t_start) {
        std::vector<ScanFeatures> all;
        all.reserve(per_scan_.size());
        for (const auto& s : per_scan_) all.push_back(*s);
        per_scan_.clear();
        features_ = detail::concatenate(std::move(all));
        detail::add_timing(result_, "features", seconds_since(t_start));
        result_.features = features_.total();
        result_.feature_count = features_.features.size();
        result_.feature_scan_begin = features_.scan_begin;

        t_learning_ = Clock::now();
        learner_ = std::make_unique<AlphabetLearner>(
            data_, features_.features, learner_settings(config_), options_.fixed_alphabet);
        if (options_.fixed_alphabet != nullptr) return;  // encode: no rounds
        session_ = std::make_unique<LearningSession>(*learner_, config_, data_, options_.input_path,
                                                     options_.show_progress, options_.on_round,
                                                     options_.checkpoints);
    }

    const Dataset& data_;
    const PipelineConfig& config_;
    const RunOptions& options_;
    std::vector<std::shared_ptr<const ScanFeatures>> per_scan_;
    DatasetFeatures features_;
    std::unique_ptr<AlphabetLearner> learner_;
    std::unique_ptr<LearningSession> session_;
    Clock::time_point t_learning_;
    RunResult result_;
};

}  // namespace

RunResult run_graph(const Dataset& data, const PipelineConfig& config, const RunOptions& options) {
    GraphRun run(data, config, options);
    return run.run();
}

}  // namespace recur3d::pipeline
