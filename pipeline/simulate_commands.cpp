// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `simulate` and `demo`.
#include "pipeline/cli.hpp"

namespace recur3d::pipeline {

void register_simulate_commands(CLI::App& /*app*/, const GlobalOptions& /*global*/, Action& /*action*/) {}

}  // namespace recur3d::pipeline
