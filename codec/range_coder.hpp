// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// An adaptive binary range coder (the carry-propagating coder of LZMA: 32-bit range, 64-bit low,
// one cached byte), with count-adaptive bit models and adaptive Exp-Golomb integer models on
// top. Every operation is integer arithmetic, so a stream decodes to the same symbols on every
// machine. Why not a library: Debian packages general-purpose compressors (zstd, xz, measured
// against this coder in docs/formats.md) but no context-modelling entropy coder as a library.
//
// Usage:
//   RangeEncoder enc;  BitModel m;  UIntModel u;
//   enc.encode(m, 1);  encode_uint(enc, u, 42);
//   std::vector<std::uint8_t> bytes = enc.finish();
//   RangeDecoder dec(bytes);  int b = dec.decode(m2);  std::uint32_t v = decode_uint(dec, u2);
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace recur3d::codec {

/// Probability that the next bit is 1, in units of 2^-16, adapting at rate 1/2^shift with the
/// shift growing from 1 to kMaxShift as the model sees bits (fast at first, then stable: close to
/// a count-based estimate for rare contexts, to an exponential window for busy ones).
struct BitModel {
    static constexpr int kMaxShift = 5;
    std::uint16_t p1 = 1 << 15;  ///< P(bit = 1)·2^16, kept in [kMin, 2^16 − kMin]
    std::uint8_t shift = 1;      ///< adaptation shift of the next update

    static constexpr int kMin = 48;
    void update(int bit) {
        const int p = p1;
        const int target = bit ? 65536 - kMin : kMin;
        int next = p + ((target - p) >> shift);
        if (next == p) next += bit ? 1 : -1;  // a shift that rounds to no change still moves
        if (next < kMin) next = kMin;
        if (next > 65536 - kMin) next = 65536 - kMin;
        p1 = static_cast<std::uint16_t>(next);
        if (shift < kMaxShift) ++shift;
    }
};

/// Encodes bits into a byte stream.
class RangeEncoder {
public:
    /// Codes `bit` (0 or 1) with model m, then adapts m.
    void encode(BitModel& m, int bit) {
        const std::uint32_t bound = (range_ >> 16) * m.p1;
        if (bit) {
            range_ = bound;
        } else {
            low_ += bound;
            range_ -= bound;
        }
        m.update(bit);
        normalize();
    }
    /// Codes the low `bits` bits of value (0..32) with probability 1/2 each, most significant
    /// first.
    void encode_direct(std::uint32_t value, int bits) {
        for (int i = bits - 1; i >= 0; --i) {
            range_ >>= 1;
            if ((value >> i) & 1U) low_ += range_;
            normalize();
        }
    }
    /// Flushes and returns the stream; the encoder is spent afterwards.
    std::vector<std::uint8_t> finish() {
        for (int i = 0; i < 5; ++i) shift_low();
        return std::move(out_);
    }
    /// Bytes written so far (a lower bound of the final size).
    std::size_t size() const { return out_.size() + cache_size_; }

private:
    void normalize() {
        while (range_ < (1U << 24)) {
            range_ <<= 8;
            shift_low();
        }
    }
    void shift_low() {
        if (static_cast<std::uint32_t>(low_) < 0xFF000000U || (low_ >> 32) != 0) {
            const auto carry = static_cast<std::uint8_t>(low_ >> 32);
            std::uint8_t temp = cache_;
            do {
                out_.push_back(static_cast<std::uint8_t>(temp + carry));
                temp = 0xFF;
            } while (--cache_size_ != 0);
            cache_ = static_cast<std::uint8_t>(low_ >> 24);
        }
        ++cache_size_;
        low_ = (low_ & 0x00FFFFFFU) << 8;
    }

    std::uint64_t low_ = 0;
    std::uint32_t range_ = 0xFFFFFFFFU;
    std::uint8_t cache_ = 0;
    std::uint64_t cache_size_ = 1;
    std::vector<std::uint8_t> out_;
};

/// Decodes what RangeEncoder wrote. Reading past the end of the stream yields zero bytes and
/// sets overrun(): a stream cut short decodes to garbage, never out of bounds (the file's CRC and
/// the decoder's count checks turn that into an error).
class RangeDecoder {
public:
    explicit RangeDecoder(std::span<const std::uint8_t> bytes) : in_(bytes) {
        for (int i = 0; i < 5; ++i) code_ = (code_ << 8) | next_byte();
    }
    int decode(BitModel& m) {
        const std::uint32_t bound = (range_ >> 16) * m.p1;
        int bit;
        if (code_ < bound) {
            range_ = bound;
            bit = 1;
        } else {
            code_ -= bound;
            range_ -= bound;
            bit = 0;
        }
        m.update(bit);
        normalize();
        return bit;
    }
    std::uint32_t decode_direct(int bits) {
        std::uint32_t v = 0;
        for (int i = 0; i < bits; ++i) {
            range_ >>= 1;
            const std::uint32_t b = code_ >= range_ ? 1U : 0U;
            if (b) code_ -= range_;
            v = (v << 1) | b;
            normalize();
        }
        return v;
    }
    /// Whether the decoder read beyond the stream (more than the encoder's 4-byte flush slack).
    bool overrun() const { return pos_ > in_.size() + 4; }

private:
    std::uint32_t next_byte() {
        const std::uint32_t b = pos_ < in_.size() ? in_[pos_] : 0U;
        ++pos_;
        return b;
    }
    void normalize() {
        while (range_ < (1U << 24)) {
            range_ <<= 8;
            code_ = (code_ << 8) | next_byte();
        }
    }

    std::span<const std::uint8_t> in_;
    std::size_t pos_ = 0;
    std::uint32_t code_ = 0;
    std::uint32_t range_ = 0xFFFFFFFFU;
};

/// An adaptive Exp-Golomb model for unsigned integers: v + 1 = 1·b_{n−1}…b_0, the length n in
/// unary with one model per position, the two leading mantissa bits modelled per n, the rest
/// direct. Values up to 2^32 − 2.
struct UIntModel {
    static constexpr int kMaxLength = 32;
    std::array<BitModel, kMaxLength + 1> length{};
    std::array<std::array<BitModel, 3>, kMaxLength + 1> mantissa{};  // [n][node of the 2-bit tree]
};

template <class Encoder>
void encode_uint(Encoder& enc, UIntModel& m, std::uint32_t v) {
    const std::uint64_t w = std::uint64_t{v} + 1;
    int n = 0;
    while ((w >> (n + 1)) != 0) ++n;  // w has n + 1 bits
    for (int i = 0; i < n; ++i) enc.encode(m.length[static_cast<std::size_t>(i)], 1);
    enc.encode(m.length[static_cast<std::size_t>(n)], 0);
    int i = n - 1;
    std::size_t node = 0;
    for (int t = 0; t < 2 && i >= 0; ++t, --i) {
        const int b = static_cast<int>((w >> i) & 1U);
        enc.encode(m.mantissa[static_cast<std::size_t>(n)][node], b);
        node = 1 + static_cast<std::size_t>(b);
    }
    if (i >= 0)
        enc.encode_direct(static_cast<std::uint32_t>(w & ((std::uint64_t{1} << (i + 1)) - 1)),
                          i + 1);
}

/// Decodes encode_uint's value; a length beyond kMaxLength (a corrupt stream) gives 2^32 − 1.
inline std::uint32_t decode_uint(RangeDecoder& dec, UIntModel& m) {
    int n = 0;
    while (n < UIntModel::kMaxLength && dec.decode(m.length[static_cast<std::size_t>(n)])) ++n;
    if (n >= UIntModel::kMaxLength) return 0xFFFFFFFFU;
    std::uint64_t w = 1;
    int i = n - 1;
    std::size_t node = 0;
    for (int t = 0; t < 2 && i >= 0; ++t, --i) {
        const int b = dec.decode(m.mantissa[static_cast<std::size_t>(n)][node]);
        w = (w << 1) | static_cast<std::uint64_t>(b);
        node = 1 + static_cast<std::size_t>(b);
    }
    if (i >= 0) w = (w << (i + 1)) | dec.decode_direct(i + 1);
    return static_cast<std::uint32_t>(w - 1);
}

/// Signed integers: a zero flag, a sign and the magnitude − 1.
struct SIntModel {
    BitModel zero;
    BitModel sign;
    UIntModel magnitude;
};

template <class Encoder>
void encode_sint(Encoder& enc, SIntModel& m, std::int32_t v) {
    enc.encode(m.zero, v == 0 ? 1 : 0);
    if (v == 0) return;
    enc.encode(m.sign, v < 0 ? 1 : 0);
    const std::uint32_t mag =
        v < 0 ? static_cast<std::uint32_t>(-(std::int64_t{v})) : static_cast<std::uint32_t>(v);
    encode_uint(enc, m.magnitude, mag - 1);
}

inline std::int32_t decode_sint(RangeDecoder& dec, SIntModel& m) {
    if (dec.decode(m.zero)) return 0;
    const int negative = dec.decode(m.sign);
    const std::uint32_t mag = decode_uint(dec, m.magnitude);
    const std::int64_t v = std::int64_t{mag} + 1;
    if (v > 0x7FFFFFFF) return 0;  // corrupt: out of range
    return static_cast<std::int32_t>(negative ? -v : v);
}

/// Counts the ideal code length −log2 p of every bit instead of coding it, with the same model
/// updates: lets an encoder price a choice without producing bytes. Bits in 2^-16 units.
class BitCounter {
public:
    BitCounter() : table_(cost_table()) {}
    void encode(BitModel& m, int bit) {
        cost_ += price(bit ? m.p1 : 65536U - m.p1);
        m.update(bit);
    }
    void encode_direct(std::uint32_t, int bits) { cost_ += static_cast<std::uint64_t>(bits) << 16; }
    /// The same as `n` calls of encode(m, 0), in far fewer steps for long runs: once m has its
    /// full shift and sits at its least probability of a 1 (where a 0 leaves it), every further
    /// 0 costs the same.
    void encode_zeros(BitModel& m, std::size_t n) {
        for (; n > 0 && !(m.shift == BitModel::kMaxShift && m.p1 == BitModel::kMin); --n)
            encode(m, 0);
        cost_ += n * price(65536U - BitModel::kMin);
    }
    /// Total cost in bits.
    double bits() const { return static_cast<double>(cost_) / 65536.0; }

    /// −log2(i/4096)·2^16 for i = 0..4096 (0 priced as 1): the price of a bit of probability
    /// i·16/2^16, in 2^-16 bits.
    static const std::uint32_t* cost_table();

private:
    /// The price of a bit of probability p·2^-16 (one formula for single bits and runs).
    std::uint32_t price(unsigned p) const { return table_[(p + 8) >> 4]; }

    const std::uint32_t* table_;  // cost_table(), looked up once (the coder's inner loop)
    std::uint64_t cost_ = 0;
};

}  // namespace recur3d::codec
