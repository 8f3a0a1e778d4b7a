// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Names of enum-like config options. An enum E takes part by declaring, next to it,
//
//   inline constexpr EnumName<E> kENames[] = {{E::kA, "a"}, {E::kB, "b"}};
//   constexpr std::span<const EnumName<E>> enum_names(E) { return kENames; }
//
// The config visitor (pipeline/config.cpp) then parses, writes and flattens every such field
// by its names, so a config file holds the same strings as before the option became an enum,
// and an unknown name is an error listing the valid ones.
#pragma once

#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace recur3d {

/// One (value, name) pair of an enum-like option; the name is what YAML files hold.
template <class E>
struct EnumName {
    E value;
    std::string_view name;
};

/// An enum with a names table found by argument-dependent lookup of `enum_names(E{})`.
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
    { enum_names(e) } -> std::convertible_to<std::span<const EnumName<E>>>;
};

/// The name of a value; std::logic_error if the table lacks it (a bug, not a user error).
template <NamedEnum E>
std::string_view enum_name(E value) {
    for (const EnumName<E>& n : enum_names(E{}))
        if (n.value == value) return n.name;
    throw std::logic_error("enum value without a name: " +
                           std::to_string(static_cast<long long>(value)));
}

/// The value named `name` (exact match), or nullopt.
template <NamedEnum E>
std::optional<E> parse_enum(std::string_view name) {
    for (const EnumName<E>& n : enum_names(E{}))
        if (n.name == name) return n.value;
    return std::nullopt;
}

/// The valid names, "a, b or c", for error messages.
template <NamedEnum E>
std::string enum_choices() {
    const auto names = enum_names(E{});
    std::string s;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) s += i + 1 == names.size() ? " or " : ", ";
        s += names[i].name;
    }
    return s;
}

}  // namespace recur3d
