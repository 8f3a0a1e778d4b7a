// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "codec/range_coder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace recur3d::codec {
namespace {

// Bits drawn with a per-context probability; the coder must give them back, and its size must be
// close to the ideal cost −Σ log2 p of the same adaptive models (BitCounter) and to the entropy.
TEST(RangeCoder, SkewedBitsRoundTripNearTheIdealCost) {
    std::mt19937 rng(3);
    const std::array<double, 4> p1{0.02, 0.3, 0.5, 0.97};
    std::vector<int> ctx(200000), bits(ctx.size());
    double entropy = 0.0;
    for (std::size_t i = 0; i < bits.size(); ++i) {
        ctx[i] = static_cast<int>(rng() % 4);
        const double p = p1[static_cast<std::size_t>(ctx[i])];
        bits[i] = std::uniform_real_distribution<double>(0, 1)(rng) < p ? 1 : 0;
        entropy -= std::log2(bits[i] ? p : 1 - p);
    }
    RangeEncoder enc;
    BitCounter counter;
    std::array<BitModel, 4> me{}, mc{};
    for (std::size_t i = 0; i < bits.size(); ++i) {
        enc.encode(me[static_cast<std::size_t>(ctx[i])], bits[i]);
        counter.encode(mc[static_cast<std::size_t>(ctx[i])], bits[i]);
    }
    const std::vector<std::uint8_t> bytes = enc.finish();
    RangeDecoder dec(bytes);
    std::array<BitModel, 4> md{};
    for (std::size_t i = 0; i < bits.size(); ++i)
        ASSERT_EQ(dec.decode(md[static_cast<std::size_t>(ctx[i])]), bits[i]) << "bit " << i;
    EXPECT_FALSE(dec.overrun());
    const double size_bits = 8.0 * static_cast<double>(bytes.size());
    EXPECT_LT(std::abs(size_bits - counter.bits()), 0.002 * counter.bits() + 64);
    // An exponential-window model pays a little for tracking: within 4 % of the entropy.
    EXPECT_LT(size_bits, 1.04 * entropy + 64);
    EXPECT_GT(size_bits, 0.99 * entropy);
}

// A run of zeros priced in one call costs what pricing them one by one costs, and leaves the
// model where the single calls leave it: from fresh models, after runs of ones, from every shift.
TEST(RangeCoder, PricedRunsOfZerosEqualSingleZeros) {
    std::mt19937 rng(17);
    for (int trial = 0; trial < 2000; ++trial) {
        BitModel a, b;
        BitCounter one, run;
        const int ones = static_cast<int>(rng() % 40);
        for (int i = 0; i < ones; ++i) {
            const int bit = static_cast<int>(rng() % 4 != 0);
            one.encode(a, bit);
            run.encode(b, bit);
        }
        const std::size_t n = trial < 10 ? static_cast<std::size_t>(trial) : rng() % 3000;
        for (std::size_t i = 0; i < n; ++i) one.encode(a, 0);
        run.encode_zeros(b, n);
        ASSERT_EQ(one.bits(), run.bits()) << "trial " << trial << ", " << n << " zeros";
        ASSERT_EQ(a.p1, b.p1);
        ASSERT_EQ(a.shift, b.shift);
    }
}

TEST(RangeCoder, IntegersAndDirectBitsRoundTrip) {
    std::mt19937 rng(5);
    std::vector<std::uint32_t> u{0, 1, 2, 3, 4, 7, 8, 255, 256, 65535, 1U << 20, 0xFFFFFFFEU};
    std::vector<std::int32_t> s{0, 1, -1, 2, -2, 1000, -1000, 2147483647, -2147483647};
    for (int i = 0; i < 5000; ++i) {
        u.push_back(static_cast<std::uint32_t>(rng() >> (rng() % 32)));
        s.push_back(static_cast<std::int32_t>(rng() >> (1 + rng() % 31)) * (rng() % 2 ? 1 : -1));
    }
    RangeEncoder enc;
    UIntModel um;
    SIntModel sm;
    for (std::size_t i = 0; i < u.size(); ++i) {
        encode_uint(enc, um, u[i]);
        enc.encode_direct(u[i], 32);
        enc.encode_direct(u[i] & 7U, 3);
    }
    for (std::int32_t v : s) encode_sint(enc, sm, v);
    const auto bytes = enc.finish();
    RangeDecoder dec(bytes);
    UIntModel um2;
    SIntModel sm2;
    for (std::size_t i = 0; i < u.size(); ++i) {
        ASSERT_EQ(decode_uint(dec, um2), u[i]);
        ASSERT_EQ(dec.decode_direct(32), u[i]);
        ASSERT_EQ(dec.decode_direct(3), u[i] & 7U);
    }
    for (std::int32_t v : s) ASSERT_EQ(decode_sint(dec, sm2), v);
    EXPECT_FALSE(dec.overrun());
}

// A stream cut short or empty decodes without reading out of bounds and reports the overrun.
TEST(RangeCoder, TruncatedAndEmptyStreamsAreFlagged) {
    RangeEncoder enc;
    UIntModel um;
    for (std::uint32_t v = 0; v < 2000; ++v) encode_uint(enc, um, v * 977U);
    const auto bytes = enc.finish();
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + bytes.size() / 2);
    RangeDecoder dec(cut);
    UIntModel um2;
    for (std::uint32_t v = 0; v < 2000; ++v) decode_uint(dec, um2);
    EXPECT_TRUE(dec.overrun());
    RangeDecoder empty(std::span<const std::uint8_t>{});
    BitModel m;
    for (int i = 0; i < 100; ++i) empty.decode(m);
    EXPECT_TRUE(empty.overrun());
}

// The model adapts: a long run of one value costs a vanishing number of bits per symbol.
TEST(RangeCoder, ConstantRunCostsLittle) {
    RangeEncoder enc;
    UIntModel um;
    for (int i = 0; i < 100000; ++i) encode_uint(enc, um, 5);
    EXPECT_LT(enc.finish().size(), 100000U * 5 / 100 / 8 + 16);  // < 0.05 bit a symbol
}

}  // namespace
}  // namespace recur3d::codec
