// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fixtures shared by the io tests: a fresh temp folder per test, raw file writes, error texts.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "io/input_config.hpp"

namespace recur3d::test {

/// A new, empty folder named prefix + the running test's name + the process id under the system
/// temp folder (the id keeps test runs of two build trees on one machine apart).
inline std::filesystem::path fresh_temp_dir(const std::string& prefix) {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() /
        (prefix + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
         std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

/// Writes bytes to a file as they are (for malformed fixtures).
inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
    std::ofstream out(p, std::ios::binary);
    out << bytes;
}

/// The what() of the std::runtime_error f throws, "" if it throws none.
template <class F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

/// Reader settings that keep every point and give α, so tiny fixtures need no estimation.
inline io::InputConfig keep_all(double alpha_deg = 1.0) {
    io::InputConfig c;
    c.drop_duplicates = false;
    c.alpha_h_deg = alpha_deg;
    c.alpha_v_deg = alpha_deg;
    return c;
}

}  // namespace recur3d::test
