// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/r3d_file.hpp"

#include <zlib.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/memory_limit.hpp"
#include "stages/hash.hpp"

namespace recur3d::io {
namespace {

constexpr std::size_t kHeaderBytes = 12;
constexpr std::size_t kSectionHeaderBytes = 16;
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

// How many symbols (cells, instances, words) a range-coded stream of n bytes can hold at most:
// a binary decision costs at least −log2(1 − 48/65536) ≈ 1/946 bit (codec/range_coder.hpp's
// probability floor), so a byte codes at most ~7570 decisions, and every symbol takes at least
// one (a further return of a pixel: its range step; an empty word: its count). The slack covers
// the coder's 5-byte start and flush. Counts beyond this are damaged headers, refused before
// the decoder reserves anything for them.
constexpr std::uint64_t kMaxSymbolsPerByte = 7600;
constexpr std::uint64_t kCoderSlack = 16;

std::uint32_t crc32_of(std::span<const std::uint8_t> bytes) {
    uLong crc = crc32(0L, Z_NULL, 0);
    // zlib takes uInt lengths: feed large payloads in pieces.
    std::size_t at = 0;
    while (at < bytes.size()) {
        const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1U << 30);
        crc = crc32(crc, bytes.data() + at, static_cast<uInt>(n));
        at += n;
    }
    return static_cast<std::uint32_t>(crc);
}

// The writing half of a section description: appends little-endian fields.
class Writer {
public:
    static constexpr bool kReading = false;
    void u8(const std::uint8_t& v) { out_.push_back(v); }
    void varint(const std::uint64_t& v) {
        std::uint64_t x = v;
        do {
            std::uint8_t b = x & 0x7F;
            x >>= 7;
            if (x != 0) b |= 0x80;
            out_.push_back(b);
        } while (x != 0);
    }
    void u32(const std::uint32_t& v) { varint(v); }
    void f64(const double& v) {
        const auto bits = std::bit_cast<std::uint64_t>(v);
        for (int i = 0; i < 8; ++i) out_.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    }
    void str(const std::string& s) {
        varint(s.size());
        out_.insert(out_.end(), s.begin(), s.end());
    }
    void blob(const std::vector<std::uint8_t>& b) {
        varint(b.size());
        out_.insert(out_.end(), b.begin(), b.end());
    }
    /// Writes the element count of `v`.
    template <class T>
    void count(const std::vector<T>& v, std::size_t /*min_item_bytes*/) {
        varint(v.size());
    }
    std::vector<std::uint8_t>& bytes() { return out_; }
    [[noreturn]] void fail(const std::string& what) const { throw std::logic_error(what); }

private:
    std::vector<std::uint8_t> out_;
};

// The reading half: bounds-checked, every failure names the file and the section.
class Reader {
public:
    static constexpr bool kReading = true;
    Reader(std::span<const std::uint8_t> in, std::string where)
        : in_(in), where_(std::move(where)) {}
    void u8(std::uint8_t& v) {
        need(1);
        v = in_[at_++];
    }
    void varint(std::uint64_t& v) {
        v = 0;
        for (int shift = 0;; shift += 7) {
            if (shift > 63) fail("a varint longer than 64 bits");
            need(1);
            const std::uint8_t b = in_[at_++];
            v |= static_cast<std::uint64_t>(b & 0x7F) << shift;
            if ((b & 0x80) == 0) break;
        }
    }
    void u32(std::uint32_t& v) {
        std::uint64_t x;
        varint(x);
        if (x > 0xFFFFFFFFULL) fail("a count beyond 2^32");
        v = static_cast<std::uint32_t>(x);
    }
    void f64(double& v) {
        need(8);
        std::uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(in_[at_++]) << (8 * i);
        v = std::bit_cast<double>(bits);
    }
    void str(std::string& s) {
        std::uint64_t n;
        varint(n);
        need(n);
        s.assign(reinterpret_cast<const char*>(in_.data() + at_), static_cast<std::size_t>(n));
        at_ += static_cast<std::size_t>(n);
    }
    void blob(std::vector<std::uint8_t>& b) {
        std::uint64_t n;
        varint(n);
        need(n);
        b.assign(in_.begin() + static_cast<std::ptrdiff_t>(at_),
                 in_.begin() + static_cast<std::ptrdiff_t>(at_ + n));
        at_ += static_cast<std::size_t>(n);
    }
    /// Reads a count and sizes `v`, refusing counts the remaining bytes cannot hold (each item
    /// takes at least min_item_bytes), so a damaged count never drives a huge allocation.
    template <class T>
    void count(std::vector<T>& v, std::size_t min_item_bytes) {
        std::uint64_t n;
        varint(n);
        if (n > (in_.size() - at_) / std::max<std::size_t>(min_item_bytes, 1))
            fail("a count of " + std::to_string(n) + " that the remaining " +
                 std::to_string(in_.size() - at_) + " bytes cannot hold");
        v.resize(static_cast<std::size_t>(n));
    }
    void finish() const {
        if (at_ != in_.size())
            fail(std::to_string(in_.size() - at_) + " bytes after the last field");
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error(where_ + ": " + what);
    }

private:
    void need(std::uint64_t n) const {
        if (n > in_.size() - at_)
            fail("truncated (a field needs " + std::to_string(n) + " bytes, " +
                 std::to_string(in_.size() - at_) + " left)");
    }
    std::span<const std::uint8_t> in_;
    std::string where_;
    std::size_t at_ = 0;
};

// One description of each section, shared by writing and reading (S is const when writing).
template <class A, class S>
void describe_config(A& a, S& f) {
    a.str(f.writer);
    // The config text deflated (zlib): about 2.5× smaller than the YAML.
    if constexpr (A::kReading) {
        std::vector<std::uint8_t> packed;
        std::uint64_t plain_size;
        a.varint(plain_size);
        a.blob(packed);
        if (plain_size > (std::uint64_t{1} << 24)) a.fail("a config of more than 16 MiB");
        f.config_yaml.resize(static_cast<std::size_t>(plain_size));
        uLongf n = static_cast<uLongf>(plain_size);
        if (uncompress(reinterpret_cast<Bytef*>(f.config_yaml.data()), &n, packed.data(),
                       static_cast<uLong>(packed.size())) != Z_OK ||
            n != plain_size)
            a.fail("the config text does not inflate");
    } else {
        uLongf n = compressBound(static_cast<uLong>(f.config_yaml.size()));
        std::vector<std::uint8_t> packed(n);
        if (compress2(packed.data(), &n, reinterpret_cast<const Bytef*>(f.config_yaml.data()),
                      static_cast<uLong>(f.config_yaml.size()), 9) != Z_OK)
            throw std::runtime_error("zlib compress2 failed on the config text");
        packed.resize(n);
        a.varint(f.config_yaml.size());
        a.blob(packed);
    }
}

template <class A, class S>
void describe_pose(A& a, S& T) {
    // 0 = identity (most single scans), 1 = rotation row-major then translation.
    std::uint8_t kind = 0;
    if constexpr (!A::kReading) kind = T.isApprox(Eigen::Isometry3d::Identity(), 0.0) ? 0 : 1;
    a.u8(kind);
    if (kind > 1) a.fail("unknown pose kind " + std::to_string(kind));
    if constexpr (A::kReading) T = Eigen::Isometry3d::Identity();
    if (kind == 0) return;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a.f64(T.matrix()(r, c));
    for (int r = 0; r < 3; ++r) a.f64(T.matrix()(r, 3));
}

template <class A, class S>
void describe_scans(A& a, S& f) {
    a.count(f.scans, 5);
    for (auto& s : f.scans) {
        a.str(s.name);
        describe_pose(a, s.T_world_sensor);
        a.f64(s.alpha_rad);
        a.f64(s.sigma_factor);
        a.varint(s.points);
        if constexpr (A::kReading) {
            // What the decoders compute with: a finite pose, α and σ factor in range.
            if (!s.T_world_sensor.matrix().allFinite())
                a.fail("scan '" + s.name + "': the sensor pose is not finite");
            if (!(s.alpha_rad > 0.0 && s.alpha_rad <= 3.14159265358979323846))
                a.fail("scan '" + s.name + "': alpha " + std::to_string(s.alpha_rad) +
                       " rad is not in (0, pi]");
            if (!(s.sigma_factor > 0.0 && std::isfinite(s.sigma_factor)))
                a.fail("scan '" + s.name + "': sigma factor " + std::to_string(s.sigma_factor) +
                       " is not a finite number > 0");
        }
    }
}

template <class A, class S>
void describe_alphabet(A& a, S& al) {
    a.u32(al.words);
    a.varint(al.hash);
    a.str(al.link);
    a.blob(al.bytes);
    if constexpr (A::kReading) {
        if (al.link.empty() && al.words > kMaxSymbolsPerByte * (al.bytes.size() + kCoderSlack))
            a.fail(std::to_string(al.words) + " words in " + std::to_string(al.bytes.size()) +
                   " bytes (a coded word takes more than 1/" + std::to_string(kMaxSymbolsPerByte) +
                   " byte)");
    }
}

template <class A, class S>
void describe_instances(A& a, S& f) {
    a.f64(f.quantization.position_factor);
    a.f64(f.quantization.rotation_factor);
    if constexpr (A::kReading) {
        if (!(f.quantization.position_factor > 0.0 && f.quantization.position_factor <= 1.0 &&
              f.quantization.rotation_factor > 0.0 && f.quantization.rotation_factor <= 1.0))
            a.fail("quantisation factors outside (0, 1]");
    }
    a.count(f.instances, 2);
    for (auto& inst : f.instances) {
        a.u32(inst.count);
        a.blob(inst.bytes);
        if constexpr (A::kReading) {
            if (inst.count > kMaxSymbolsPerByte * (inst.bytes.size() + kCoderSlack))
                a.fail(std::to_string(inst.count) + " instances in " +
                       std::to_string(inst.bytes.size()) +
                       " bytes (a coded instance takes more "
                       "than 1/" +
                       std::to_string(kMaxSymbolsPerByte) + " byte)");
        }
    }
}

template <class A, class S>
void describe_residual(A& a, S& f) {
    a.count(f.residual, 25);
    for (auto& r : f.residual) {
        a.f64(r.grid.azimuth_step_rad);
        a.f64(r.grid.elevation_step_rad);
        a.f64(r.grid.log_range_step);
        a.count(r.bands, 2);
        for (auto& b : r.bands) {
            a.u32(b.cells);
            a.blob(b.bytes);
        }
        if constexpr (A::kReading) {
            const auto& g = r.grid;
            // The grid's size before the decoder allocates rows of it: at most the 2^24 columns
            // and 2^23 rows codec::make_grid ever makes (steps 0 when the residual is empty).
            const bool empty =
                g.azimuth_step_rad == 0.0 && g.elevation_step_rad == 0.0 && g.log_range_step == 0.0;
            if (!(empty && r.bands.empty()) &&
                !(g.azimuth_step_rad >= kTwoPi / (1 << 24) && g.azimuth_step_rad <= kTwoPi &&
                  g.elevation_step_rad >= kPi / (1 << 23) && g.elevation_step_rad <= kPi &&
                  g.log_range_step > 0.0 && g.log_range_step <= 10.0))
                a.fail("a residual grid with steps " + std::to_string(g.azimuth_step_rad) + ", " +
                       std::to_string(g.elevation_step_rad) + " rad and " +
                       std::to_string(g.log_range_step) +
                       " in log range (expected at most 2^24 columns, 2^23 rows, a log-range "
                       "step in (0, 10])");
            for (const auto& b : r.bands)
                if (b.cells > kMaxSymbolsPerByte * (b.bytes.size() + kCoderSlack))
                    a.fail("a band of " + std::to_string(b.cells) + " cells in " +
                           std::to_string(b.bytes.size()) +
                           " bytes (a range-coded cell takes more than 1/" +
                           std::to_string(kMaxSymbolsPerByte) + " byte)");
        }
    }
}

void put_le(std::vector<std::uint8_t>& out, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get_le(std::span<const std::uint8_t> in, std::size_t at, int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i)
        v |= static_cast<std::uint64_t>(in[at + static_cast<std::size_t>(i)]) << (8 * i);
    return v;
}

struct SectionOut {
    const char* tag;
    std::vector<std::uint8_t> payload;
};

std::vector<std::uint8_t> assemble(std::vector<SectionOut> sections,
                                   std::vector<R3dSection>* sizes) {
    std::vector<std::uint8_t> out(kR3dMagic.begin(), kR3dMagic.end());
    put_le(out, kR3dVersion, 2);
    put_le(out, sections.size(), 2);
    put_le(out, crc32_of(out), 4);
    if (sizes != nullptr) sizes->clear();
    for (const auto& s : sections) {
        out.insert(out.end(), s.tag, s.tag + 4);
        put_le(out, s.payload.size(), 8);
        put_le(out, crc32_of(s.payload), 4);
        out.insert(out.end(), s.payload.begin(), s.payload.end());
        if (sizes != nullptr) sizes->push_back({s.tag, kSectionHeaderBytes + s.payload.size()});
    }
    return out;
}

struct SectionIn {
    std::string tag;
    std::span<const std::uint8_t> payload;
};

std::vector<SectionIn> disassemble(std::span<const std::uint8_t> bytes,
                                   const std::string& name,
                                   std::vector<R3dSection>* sizes) {
    if (bytes.size() < kHeaderBytes)
        throw std::runtime_error(name + ": header: truncated (" + std::to_string(bytes.size()) +
                                 " bytes)");
    if (!std::equal(kR3dMagic.begin(), kR3dMagic.end(), bytes.begin()))
        throw std::runtime_error(name + ": header: not a recur3d compact file (bad magic)");
    const auto version = static_cast<std::uint16_t>(get_le(bytes, 4, 2));
    if (get_le(bytes, 8, 4) != crc32_of(bytes.subspan(0, 8)))
        throw std::runtime_error(name + ": header: CRC mismatch (the file is damaged)");
    if (version > kR3dVersion)
        throw std::runtime_error(name + ": header: format version " + std::to_string(version) +
                                 " is newer than this reader's " + std::to_string(kR3dVersion) +
                                 " (update recur3d)");
    if (version < 1) throw std::runtime_error(name + ": header: format version 0 is not valid");
    const auto n = static_cast<std::size_t>(get_le(bytes, 6, 2));
    std::vector<SectionIn> sections;
    std::size_t at = kHeaderBytes;
    if (sizes != nullptr) sizes->clear();
    for (std::size_t i = 0; i < n; ++i) {
        if (bytes.size() - at < kSectionHeaderBytes)
            throw std::runtime_error(name + ": section " + std::to_string(i + 1) + " of " +
                                     std::to_string(n) +
                                     ": truncated (the file ends in its header)");
        const std::string tag(reinterpret_cast<const char*>(bytes.data() + at), 4);
        const std::uint64_t length = get_le(bytes, at + 4, 8);
        const auto crc = static_cast<std::uint32_t>(get_le(bytes, at + 12, 4));
        at += kSectionHeaderBytes;
        if (length > bytes.size() - at)
            throw std::runtime_error(name + ": section " + tag + ": truncated (" +
                                     std::to_string(length) + " bytes stated, " +
                                     std::to_string(bytes.size() - at) + " left)");
        const auto payload = bytes.subspan(at, static_cast<std::size_t>(length));
        if (crc32_of(payload) != crc)
            throw std::runtime_error(name + ": section " + tag +
                                     ": CRC mismatch (the section is damaged)");
        sections.push_back({tag, payload});
        if (sizes != nullptr) sizes->push_back({tag, kSectionHeaderBytes + length});
        at += static_cast<std::size_t>(length);
    }
    if (at != bytes.size())
        throw std::runtime_error(name + ": " + std::to_string(bytes.size() - at) +
                                 " bytes after the last section");
    return sections;
}

template <class Describe>
std::vector<std::uint8_t> payload_of(Describe&& describe) {
    Writer w;
    describe(w);
    return std::move(w.bytes());
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error(path + ": cannot create " + tmp);
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) {
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            throw std::runtime_error(path + ": writing " + tmp + " failed (disk full?)");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw std::runtime_error(path + ": cannot rename " + tmp + ": " + ec.message());
}

std::vector<std::uint8_t> read_bytes(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw std::runtime_error(path + (std::filesystem::exists(path, ec)
                                             ? ": expected a regular file"
                                             : ": no such file"));
    check_memory(path, "the whole file read into memory", std::filesystem::file_size(path, ec));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open");
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
    if (in.bad()) throw std::runtime_error(path + ": read error");
    return bytes;
}

}  // namespace

std::vector<std::uint8_t> serialize_r3d(const R3dFile& file, std::vector<R3dSection>* sections) {
    if (file.instances.size() != file.scans.size() || file.residual.size() != file.scans.size())
        throw std::invalid_argument("serialize_r3d: one instance and one residual entry per scan");
    std::vector<SectionOut> s;
    s.push_back({"CONF", payload_of([&](Writer& w) { describe_config(w, file); })});
    s.push_back({"SCAN", payload_of([&](Writer& w) { describe_scans(w, file); })});
    s.push_back({"ALPH", payload_of([&](Writer& w) { describe_alphabet(w, file.alphabet); })});
    s.push_back({"INST", payload_of([&](Writer& w) { describe_instances(w, file); })});
    s.push_back({"RESI", payload_of([&](Writer& w) { describe_residual(w, file); })});
    return assemble(std::move(s), sections);
}

R3dFile parse_r3d(std::span<const std::uint8_t> bytes,
                  const std::string& name,
                  std::vector<R3dSection>* sections) {
    const auto in = disassemble(bytes, name, sections);
    R3dFile f;
    const char* order[] = {"CONF", "SCAN", "ALPH", "INST", "RESI"};
    if (in.size() != 5)
        throw std::runtime_error(name + ": header: " + std::to_string(in.size()) +
                                 " sections, version 1 has 5");
    for (std::size_t i = 0; i < 5; ++i) {
        if (in[i].tag != order[i])
            throw std::runtime_error(name + ": section " + std::to_string(i + 1) + " is '" +
                                     in[i].tag + "', expected " + order[i]);
        Reader r(in[i].payload, name + ": section " + in[i].tag);
        switch (i) {
            case 0:
                describe_config(r, f);
                break;
            case 1:
                describe_scans(r, f);
                break;
            case 2:
                describe_alphabet(r, f.alphabet);
                break;
            case 3:
                describe_instances(r, f);
                break;
            default:
                describe_residual(r, f);
                break;
        }
        r.finish();
    }
    if (f.instances.size() != f.scans.size() || f.residual.size() != f.scans.size())
        throw std::runtime_error(name +
                                 ": section INST/RESI: " + std::to_string(f.instances.size()) +
                                 "/" + std::to_string(f.residual.size()) + " entries for " +
                                 std::to_string(f.scans.size()) + " scans");
    // What decoding will hold at once: every cell (12 bytes) and its point (12 bytes), every
    // instance (its pose, 136 bytes) with its placed word points counted when they are known.
    std::uint64_t cells = 0, instances = 0;
    for (const auto& r : f.residual) cells += r.cells();
    for (const auto& i : f.instances) instances += i.count;
    check_memory(name,
                 "decoding " + std::to_string(cells) + " cells and " + std::to_string(instances) +
                     " instances",
                 cells * 24 + instances * 136);
    return f;
}

std::uint64_t write_r3d(const std::string& path, const R3dFile& file) {
    const auto bytes = serialize_r3d(file);
    write_bytes(path, bytes);
    return bytes.size();
}

R3dFile read_r3d(const std::string& path, std::vector<R3dSection>* sections) {
    return parse_r3d(read_bytes(path), path, sections);
}

std::uint64_t write_r3a(const std::string& path, const R3dAlphabet& alphabet) {
    std::vector<SectionOut> s;
    s.push_back({"ALPH", payload_of([&](Writer& w) { describe_alphabet(w, alphabet); })});
    const auto bytes = assemble(std::move(s), nullptr);
    write_bytes(path, bytes);
    return bytes.size();
}

R3dAlphabet read_r3a(const std::string& path) {
    const auto bytes = read_bytes(path);
    const auto in = disassemble(bytes, path, nullptr);
    if (in.size() != 1 || in[0].tag != "ALPH")
        throw std::runtime_error(path + ": not an alphabet file (expected one ALPH section)");
    R3dAlphabet a;
    Reader r(in[0].payload, path + ": section ALPH");
    describe_alphabet(r, a);
    r.finish();
    if (!a.link.empty())
        throw std::runtime_error(path + ": section ALPH: an alphabet file cannot link to another");
    if (content_hash(a.bytes) != a.hash)
        throw std::runtime_error(path + ": section ALPH: content hash mismatch");
    return a;
}

std::uint64_t content_hash(std::span<const std::uint8_t> bytes) {
    std::uint64_t h = mix64(bytes.size() ^ 0x72336431ULL);
    for (std::size_t i = 0; i < bytes.size(); i += 8) {
        std::uint64_t w = 0;
        for (std::size_t j = 0; j < 8 && i + j < bytes.size(); ++j)
            w |= static_cast<std::uint64_t>(bytes[i + j]) << (8 * j);
        h = mix64(h ^ w) + 0x9e3779b97f4a7c15ULL;
    }
    return h;
}

}  // namespace recur3d::io
