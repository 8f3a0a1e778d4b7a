// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the input as a model file and as a checkpoint (HDF5). A model that reads is used
// as `reconstruct` and `encode` use it: its stored config validated, R̂ rebuilt from the alphabet
// and the instances (the index arrays must have been checked before this).
#include "io/model_file.hpp"
#include "pipeline/evaluation.hpp"
#include "stages/reconstruction.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace recur3d;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = fuzz::write_scratch("model.h5", data, size);
    fuzz::expect_clean([&] {
        const io::ModelFile m = io::read_model_file(path);
        pipeline::model_config(m, path);
        std::size_t word_points = 0;
        for (const Word& w : m.alphabet.words) word_points += w.points.size();
        // R̂ of a small model (a large one is valid too, just slow to rebuild per input).
        if (m.model.instances.size() * (word_points + 1) < 2'000'000)
            reconstruct(m.alphabet, m.model, m.epsilon_m);
    });
    fuzz::expect_clean([&] { io::read_alphabet(path); });
    fuzz::expect_clean([&] { io::read_checkpoint(path); });
    return 0;
}
