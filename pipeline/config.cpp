// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "stages/enum_names.hpp"

namespace recur3d::pipeline {
namespace {

template <class T, class V>
concept Section = requires(T& t, V& v) {
    t.visit(v);
};

template <class T>
concept Validating = requires(const T& t) {
    t.validate();
};

template <class T>
std::string type_name() {
    if constexpr (NamedEnum<T>) return enum_choices<T>();
    if constexpr (std::is_same_v<T, bool>) return "a boolean";
    if constexpr (std::is_same_v<T, std::string>) return "a string";
    if constexpr (std::is_floating_point_v<T>) return "a number";
    if constexpr (std::is_unsigned_v<T>) return "a non-negative integer";
    return "an integer";
}

/// Reads the keys a node sets into a config, rejecting keys it does not know.
class YamlReader {
public:
    YamlReader(const YAML::Node& node, std::string prefix, const std::string& origin)
        : node_(node), prefix_(std::move(prefix)), origin_(origin) {}

    template <class T>
    void operator()(const char* key, T& value) {
        known_.insert(key);
        const YAML::Node child = node_[key];
        if (!child) return;
        const std::string full = prefix_ + key;
        if constexpr (Section<T, YamlReader>) {
            if (!child.IsMap())
                throw std::runtime_error("config key '" + full + "' in " + origin_ +
                                         ": expected a section (map)");
            YamlReader sub(child, full + ".", origin_);
            value.visit(sub);
            sub.reject_unknown();
        } else {
            if (!child.IsScalar())
                throw std::runtime_error("config key '" + full + "' in " + origin_ + ": expected " +
                                         type_name<T>());
            const std::string text = child.Scalar();
            if constexpr (NamedEnum<T>) {
                const auto parsed = parse_enum<T>(text);
                if (!parsed)
                    throw std::runtime_error("config key '" + full + "' in " + origin_ +
                                             ": expected " + enum_choices<T>() + ", found '" +
                                             text + "'");
                value = *parsed;
            } else {
                try {
                    if constexpr (std::is_unsigned_v<T> && !std::is_same_v<T, bool>) {
                        if (!text.empty() && text[0] == '-') throw YAML::Exception({}, "negative");
                    }
                    value = child.as<T>();
                } catch (const YAML::Exception&) {
                    throw std::runtime_error("config key '" + full + "' in " + origin_ +
                                             ": expected " + type_name<T>() + ", found '" + text +
                                             "'");
                }
            }
        }
    }

    /// Refuses keys this section does not know, keys that are not plain names and keys given
    /// twice (yaml-cpp keeps both and reads the first: a later value would be ignored silently).
    void reject_unknown() const {
        std::set<std::string> seen;
        for (const auto& kv : node_) {
            if (!kv.first.IsScalar())
                throw std::runtime_error("config " + origin_ +
                                         ": expected a key name in section '" +
                                         (prefix_.empty() ? std::string("(top)") : prefix_) +
                                         "', found a list or map as a key");
            const auto key = kv.first.Scalar();
            if (!known_.count(key))
                throw std::runtime_error("unknown config key '" + prefix_ + key + "' in " +
                                         origin_);
            if (!seen.insert(key).second)
                throw std::runtime_error("config key '" + prefix_ + key + "' in " + origin_ +
                                         ": given twice");
        }
    }

private:
    const YAML::Node node_;
    std::string prefix_;
    const std::string& origin_;
    std::set<std::string> known_;
};

/// Writes every key of a config into a YAML emitter.
class YamlWriter {
public:
    explicit YamlWriter(YAML::Emitter& out) : out_(out) {}
    template <class T>
    void operator()(const char* key, T& value) {
        out_ << YAML::Key << key << YAML::Value;
        if constexpr (Section<T, YamlWriter>) {
            out_ << YAML::BeginMap;
            value.visit(*this);
            out_ << YAML::EndMap;
        } else if constexpr (std::is_floating_point_v<T>) {
            std::ostringstream s;
            s.precision(17);
            s << value;
            std::string text = s.str();
            // Keep doubles recognisable as numbers with a fraction ("1" → "1.0").
            if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
            out_ << text;
        } else if constexpr (std::is_same_v<T, std::string>) {
            out_ << YAML::DoubleQuoted << value;
        } else if constexpr (NamedEnum<T>) {
            // Quoted like a string: enum options were strings before and keep their YAML text.
            out_ << YAML::DoubleQuoted << std::string(enum_name(value));
        } else if constexpr (std::is_same_v<T, bool>) {
            out_ << (value ? "true" : "false");
        } else {
            out_ << value;
        }
    }

private:
    YAML::Emitter& out_;
};

class Flattener {
public:
    explicit Flattener(std::vector<std::pair<std::string, std::string>>& rows,
                       std::string prefix = "")
        : rows_(rows), prefix_(std::move(prefix)) {}
    template <class T>
    void operator()(const char* key, T& value) {
        const std::string full = prefix_ + key;
        if constexpr (Section<T, Flattener>) {
            Flattener sub(rows_, full + ".");
            value.visit(sub);
        } else if constexpr (std::is_floating_point_v<T>) {
            std::ostringstream s;
            s.precision(17);
            s << value;
            rows_.emplace_back(full, s.str());
        } else if constexpr (std::is_same_v<T, std::string>) {
            rows_.emplace_back(full, value);
        } else if constexpr (NamedEnum<T>) {
            rows_.emplace_back(full, std::string(enum_name(value)));
        } else if constexpr (std::is_same_v<T, bool>) {
            rows_.emplace_back(full, value ? "true" : "false");
        } else {
            rows_.emplace_back(full, std::to_string(value));
        }
    }

private:
    std::vector<std::pair<std::string, std::string>>& rows_;
    std::string prefix_;
};

class Validator {
public:
    Validator(std::string prefix, const std::string& origin)
        : prefix_(std::move(prefix)), origin_(origin) {}
    template <class T>
    void operator()(const char* key, T& value) {
        if constexpr (std::is_floating_point_v<T>) {
            // Every number of the config is finite: .inf and .nan parse as doubles, and a
            // struct's range check (`x > 0`) lets inf through and NaN compares false everywhere.
            if (!std::isfinite(value))
                throw std::runtime_error("invalid config in " + origin_ + ": " + prefix_ + key +
                                         " must be a finite number, found " +
                                         (std::isnan(value) ? "nan"
                                          : value > 0       ? "inf"
                                                            : "-inf"));
        }
        if constexpr (Section<T, Validator>) {
            Validator sub(prefix_ + key + ".", origin_);
            value.visit(sub);
            if constexpr (Validating<T>) {
                try {
                    value.validate();
                } catch (const std::invalid_argument& e) {
                    throw std::runtime_error("invalid config in " + origin_ + ": " + prefix_ + key +
                                             "." + e.what());
                }
            }
        }
    }

private:
    std::string prefix_;
    const std::string& origin_;
};

}  // namespace

PipelineConfig parse_config(const std::string& yaml_text,
                            const std::string& origin,
                            const PipelineConfig& base) {
    YAML::Node root;
    try {
        root = YAML::Load(yaml_text);
    } catch (const YAML::Exception& e) {
        throw std::runtime_error("cannot parse YAML in " + origin + ": " + e.what());
    }
    PipelineConfig config = base;
    if (root.IsNull()) return config;
    if (!root.IsMap())
        throw std::runtime_error("config " + origin + ": expected a YAML map at the top");
    YamlReader reader(root, "", origin);
    config.visit(reader);
    reader.reject_unknown();
    return config;
}

PipelineConfig load_config_file(const std::string& path, const PipelineConfig& base) {
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::BadFile&) {
        throw std::runtime_error("cannot open config file " + path);
    } catch (const YAML::Exception& e) {
        throw std::runtime_error("cannot parse YAML in " + path + ": " + e.what());
    }
    return parse_config(YAML::Dump(root), path, base);
}

void apply_override(PipelineConfig& config,
                    const std::string& assignment,
                    const std::string& origin) {
    const std::string where = origin.empty() ? "--set " + assignment : origin;
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw std::runtime_error(where + ": expected section.key=value, got '" + assignment + "'");
    const std::string key = assignment.substr(0, eq);
    const std::string value = assignment.substr(eq + 1);
    // Build {a: {b: value}} and read it over the current config with the normal checks.
    YAML::Node root;
    YAML::Node node = root;
    std::size_t start = 0;
    std::vector<std::string> parts;
    while (true) {
        const auto dot = key.find('.', start);
        parts.push_back(key.substr(start, dot - start));
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    YAML::Emitter out;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
        out << YAML::BeginMap << YAML::Key << parts[i] << YAML::Value;
    out << YAML::BeginMap << YAML::Key << parts.back() << YAML::Value << value << YAML::EndMap;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) out << YAML::EndMap;
    config = parse_config(out.c_str(), where, config);
}

void validate(const PipelineConfig& config, const std::string& origin) {
    PipelineConfig copy = config;
    Validator v("", origin);
    copy.visit(v);
}

std::string to_yaml(const PipelineConfig& config) {
    PipelineConfig copy = config;
    YAML::Emitter out;
    out << YAML::BeginMap;
    YamlWriter writer(out);
    copy.visit(writer);
    out << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

namespace {
// The top-level sections that change no number of a run (result_yaml).
bool is_execution_section(std::string_view key) { return key == "run" || key == "render"; }

// Passes every key but the execution sections on to a YamlWriter.
class ResultWriter {
public:
    explicit ResultWriter(YamlWriter& writer) : writer_(writer) {}
    template <class T>
    void operator()(const char* key, T& value) {
        if (!is_execution_section(key)) writer_(key, value);
    }

private:
    YamlWriter& writer_;
};
}  // namespace

std::string result_yaml(const PipelineConfig& config) {
    PipelineConfig copy = config;
    YAML::Emitter out;
    out << YAML::BeginMap;
    YamlWriter writer(out);
    ResultWriter result(writer);
    copy.visit(result);
    out << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

bool same_result_settings(const PipelineConfig& a, const PipelineConfig& b) {
    return result_yaml(a) == result_yaml(b);
}

std::vector<std::pair<std::string, std::string>> flatten(const PipelineConfig& config) {
    PipelineConfig copy = config;
    std::vector<std::pair<std::string, std::string>> rows;
    Flattener f(rows);
    copy.visit(f);
    return rows;
}

}  // namespace recur3d::pipeline
