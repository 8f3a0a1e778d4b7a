// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the input as a config (YAML text through parse_config and validate, as --config
// reads it); its first line also as a --set assignment. A config that passes must write back to
// YAML that parses to the same config (to_yaml ∘ parse_config is the identity on valid configs).
#include <string>

#include "pipeline/config.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace recur3d;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    fuzz::expect_clean([&] {
        const pipeline::PipelineConfig c = pipeline::parse_config(text, "fuzz input");
        pipeline::validate(c, "fuzz input");
        const std::string yaml = pipeline::to_yaml(c);
        const pipeline::PipelineConfig back = pipeline::parse_config(yaml, "written back");
        if (pipeline::to_yaml(back) != yaml)
            fuzz::finding("config round trip", "to_yaml(parse_config(to_yaml(c))) != to_yaml(c)");
    });
    fuzz::expect_clean([&] {
        pipeline::PipelineConfig c;
        pipeline::apply_override(c, text.substr(0, text.find('\n')));
        pipeline::validate(c, "fuzz --set");
    });
    return 0;
}
