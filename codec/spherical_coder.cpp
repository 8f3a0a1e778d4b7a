// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "codec/spherical_coder.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "codec/det_math.hpp"
#include "codec/range_coder.hpp"

namespace recur3d::codec {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMinRange = 1e-3;  // points closer to the sensor are coded at 1 mm

// Encoder, cost counter and decoder behind one interface, so that a single traversal of the
// range image defines the stream for all three (the decoder cannot drift from the encoder).
//
// kSkipRuns: whether the traversal may price a run of empty pixels with no occupied neighbour
// (one context, all zeros) in one step; only a counter can, and it gives the same bits.
struct EncodeOps {
    RangeEncoder& coder;
    static constexpr bool kDecoding = false;
    static constexpr bool kSkipRuns = false;
    static constexpr bool stop() { return false; }
    int bit(BitModel& m, int b) {
        coder.encode(m, b);
        return b;
    }
    std::uint32_t uint(UIntModel& m, std::uint32_t v) {
        encode_uint(coder, m, v);
        return v;
    }
    std::int32_t sint(SIntModel& m, std::int32_t v) {
        encode_sint(coder, m, v);
        return v;
    }
};

template <bool SkipRuns>
struct CountOps {
    BitCounter& coder;
    const std::atomic<double>* stop_above = nullptr;  // null: count to the end
    static constexpr bool kDecoding = false;
    static constexpr bool kSkipRuns = SkipRuns;
    bool stop() const {
        return stop_above != nullptr && coder.bits() > stop_above->load(std::memory_order_relaxed);
    }
    void zeros(BitModel& m, std::size_t n) { coder.encode_zeros(m, n); }
    int bit(BitModel& m, int b) {
        coder.encode(m, b);
        return b;
    }
    std::uint32_t uint(UIntModel& m, std::uint32_t v) {
        encode_uint(coder, m, v);
        return v;
    }
    std::int32_t sint(SIntModel& m, std::int32_t v) {
        encode_sint(coder, m, v);
        return v;
    }
};

struct DecodeOps {
    RangeDecoder& coder;
    static constexpr bool kDecoding = true;
    static constexpr bool kSkipRuns = false;
    static constexpr bool stop() { return false; }
    int bit(BitModel& m, int) { return coder.decode(m); }
    bool exhausted() const { return coder.overrun(); }
    std::uint32_t uint(UIntModel& m, std::uint32_t) { return decode_uint(coder, m); }
    std::int32_t sint(SIntModel& m, std::int32_t) { return decode_sint(coder, m); }
};

constexpr int kPad = 3;            // columns of padding either side of a row buffer
constexpr int kOccupancyBits = 8;  // neighbours in the occupancy context
constexpr int kResidualClasses = 11 * 16;

// What the coder remembers of one row: occupancy, nearest range bin and whether the pixel had
// more than one return, per column.
struct RowBuffer {
    std::vector<std::uint8_t> occ;
    std::vector<std::uint8_t> multi;
    std::vector<std::int32_t> k;
    std::vector<std::int32_t> residual;   // of the nearest return's range bin
    std::vector<std::uint32_t> occupied;  // the occupied columns (+kPad), in order
    explicit RowBuffer(std::size_t columns)
        : occ(columns + 2 * kPad, 0),
          multi(columns + 2 * kPad, 0),
          k(columns + 2 * kPad, 0),
          residual(columns + 2 * kPad, 0) {}
    void clear() {
        std::fill(occ.begin(), occ.end(), std::uint8_t{0});
        std::fill(multi.begin(), multi.end(), std::uint8_t{0});
        occupied.clear();
    }
};

struct Models {
    BitModel row_nonempty[2];
    BitModel occupied[1 << kOccupancyBits];
    BitModel multi[4];
    UIntModel extra_returns;
    UIntModel range_step;  // k increments between the returns of one pixel, minus 1
    SIntModel residual[kResidualClasses];
    UIntModel header;
};

int bit_length(std::uint32_t v) {
    int n = 0;
    while (v != 0) {
        ++n;
        v >>= 1;
    }
    return n;
}

// Prediction of a pixel's nearest range bin from causal neighbours. Range images at fine angular
// steps are sparse (a beam every 2–3 columns and rows), so the neighbours are the nearest coded
// pixels, not the adjacent ones: left = the last pixel of this row within kLeftReach columns,
// up = the nearest pixel of the kUpRows rows above within two columns, up-left = the same
// around the left pixel's column. With all three the median edge detector of LOCO-I predicts,
// else the nearest one does. The class that picks the residual's model combines the local
// gradient (or which neighbour predicted), how far the left pixel is, and how large the left
// pixel's own residual was.
constexpr int kLeftReach = 6;
constexpr int kUpRows = 3;

struct Prediction {
    std::int32_t value;
    int cls;
    int gradient = -1;      ///< with all three neighbours: the gradient class 0..6, else −1
    std::int32_t med = 0;   ///< the median predictor's value
    std::int32_t left = 0;  ///< the left pixel's value
};

// Which of the median and the left predictor has erred less lately, per gradient class (decayed
// sums of absolute errors): beams of a spinning lidar along a row often see one surface while
// the row above sees another, and then the left pixel alone predicts better.
struct PredictorChoice {
    std::array<std::uint32_t, 7> med_error{};
    std::array<std::uint32_t, 7> left_error{};
    void update(const Prediction& p, std::int32_t k) {
        if (p.gradient < 0) return;
        const auto g = static_cast<std::size_t>(p.gradient);
        const auto err = [](std::int32_t a, std::int32_t b) {
            return std::min<std::uint32_t>(static_cast<std::uint32_t>(std::abs(a - b)), 64U) << 4;
        };
        med_error[g] = med_error[g] - (med_error[g] >> 4) + err(k, p.med);
        left_error[g] = left_error[g] - (left_error[g] >> 4) + err(k, p.left);
    }
};

// The nearest occupied pixel around column x in the rows above (up[0] = the row just above).
const std::int32_t* nearest_up(const RowBuffer* const* up, std::size_t x) {
    static constexpr int kOrder[5] = {0, -1, 1, -2, 2};
    for (int r = 0; r < kUpRows; ++r)
        for (int d : kOrder) {
            const std::size_t c = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(x) + d);
            if (up[r]->occ[c] != 0) return &up[r]->k[c];
        }
    return nullptr;
}

int magnitude_class(std::int32_t residual) {
    const std::int32_t a = std::abs(residual);
    return a == 0 ? 0 : (a <= 2 ? 1 : 2);
}

// `u` and `ul` are nearest_up of x and of left_x: the caller keeps the left pixel's own (the
// rows above do not change along a row), so each pixel searches the rows above once.
Prediction predict(const RowBuffer& cur,
                   std::size_t x,
                   std::size_t left_x,  // column (+kPad) of the last pixel of the row, 0 = none
                   const std::int32_t* u,
                   const std::int32_t* ul,
                   std::int32_t last_k,
                   const PredictorChoice& choice) {
    const bool l = left_x != 0 && x - left_x <= kLeftReach;
    const int distance = l ? std::min(static_cast<int>(x - left_x), 3) - 1 : 3;  // 0..3
    const int magnitude = l ? magnitude_class(cur.residual[left_x]) : 3;         // 0..3
    const int context = distance * 4 + magnitude;                                // 0..15
    if (l && u != nullptr) {
        const std::int32_t kl = cur.k[left_x], ku = *u;
        if (ul != nullptr) {
            const std::int32_t kul = *ul;
            const std::int32_t hi = std::max(kl, ku), lo = std::min(kl, ku);
            const std::int32_t value = kul >= hi ? lo : (kul <= lo ? hi : kl + ku - kul);
            const auto activity = static_cast<std::uint32_t>(std::abs(kl - kul)) +
                                  static_cast<std::uint32_t>(std::abs(ku - kul));
            const int g = std::min(bit_length(activity), 6);
            const bool use_left = choice.left_error[static_cast<std::size_t>(g)] <
                                  choice.med_error[static_cast<std::size_t>(g)];
            return {use_left ? kl : value, g * 16 + context, g, value, kl};
        }
        return {kl, 7 * 16 + context};
    }
    if (l) return {cur.k[left_x], 8 * 16 + context};
    if (u != nullptr) return {*u, 9 * 16 + context};
    return {last_k, 10 * 16 + context};
}

// Range bins a decoded cell may have (cell_of gives |k| far below this for 1 mm .. 10^6 m).
constexpr std::int64_t kMaxRangeBin = std::int64_t{1} << 26;

void check_bin(std::int64_t k) {
    if (k > kMaxRangeBin || k < -kMaxRangeBin)
        throw std::runtime_error("a range bin " + std::to_string(k) + " outside the grid");
}

// The one traversal of the range image. Encoding and counting read `cells` (sorted, unique);
// decoding appends to `out` and checks what it decodes against the grid and `count`.
template <class Ops>
void traverse(Ops ops,
              const SphericalGrid& grid,
              std::span<const Cell> cells,
              std::vector<Cell>* out,
              std::size_t count) {
    if (count == 0) return;
    const std::int32_t columns = grid.columns(), rows = grid.rows();
    Models m;
    const auto first_row = static_cast<std::int32_t>(
        ops.uint(m.header, Ops::kDecoding ? 0U : static_cast<std::uint32_t>(cells.front().row)));
    const auto span_rows = static_cast<std::int32_t>(ops.uint(
        m.header,
        Ops::kDecoding ? 0U : static_cast<std::uint32_t>(cells.back().row - cells.front().row)));
    if (first_row < 0 || first_row >= rows || span_rows < 0 || span_rows >= rows - first_row)
        throw std::runtime_error("rows " + std::to_string(first_row) + "+" +
                                 std::to_string(span_rows) + " outside the grid's " +
                                 std::to_string(rows));
    const auto width = static_cast<std::size_t>(columns);
    // The current row and the kUpRows rows above it, rotated as the rows advance.
    std::vector<RowBuffer> buffers(kUpRows + 1, RowBuffer(width));
    RowBuffer* cur = &buffers[0];
    std::array<const RowBuffer*, kUpRows> up{};
    for (int r = 0; r < kUpRows; ++r)
        up[static_cast<std::size_t>(r)] = &buffers[static_cast<std::size_t>(r + 1)];
    std::size_t next = 0;  // encoding: the next cell to code
    std::size_t done = 0;  // cells coded so far
    std::int32_t last_k = 0;
    PredictorChoice choice;
    int prev_nonempty = 1;
    for (std::int32_t row = first_row; row <= first_row + span_rows; ++row) {
        RowBuffer* oldest = const_cast<RowBuffer*>(up[kUpRows - 1]);  // reused for this row
        for (int r = kUpRows - 1; r > 0; --r)
            up[static_cast<std::size_t>(r)] = up[static_cast<std::size_t>(r - 1)];
        up[0] = cur;
        cur = oldest;
        cur->clear();
        if (ops.stop()) return;  // a count past its bound: the caller discards it
        if constexpr (Ops::kDecoding) {
            // A corrupt header can claim millions of rows: stop at the end of the stream.
            if (ops.exhausted()) throw std::runtime_error("stream ends before its cells");
        }
        const int nonempty =
            ops.bit(m.row_nonempty[prev_nonempty],
                    Ops::kDecoding ? 0 : (next < cells.size() && cells[next].row == row));
        prev_nonempty = nonempty;
        if (!nonempty) continue;
        std::size_t left_x = 0;  // the last coded pixel of this row (+kPad), 0 = none yet
        const std::int32_t* left_up = nullptr;   // nearest_up(up, left_x)
        std::size_t up0_next = 0, up1_next = 0;  // kSkipRuns: cursors into the rows' occupied
        for (std::int32_t col = 0; col < columns; ++col) {
            const auto x = static_cast<std::size_t>(col + kPad);
            const unsigned ctx = static_cast<unsigned>(cur->occ[x - 1]) |
                                 static_cast<unsigned>(cur->occ[x - 2]) << 1 |
                                 static_cast<unsigned>(cur->occ[x - 3]) << 2 |
                                 static_cast<unsigned>(up[0]->occ[x - 1]) << 3 |
                                 static_cast<unsigned>(up[0]->occ[x]) << 4 |
                                 static_cast<unsigned>(up[0]->occ[x + 1]) << 5 |
                                 static_cast<unsigned>(up[0]->occ[x + 2]) << 6 |
                                 static_cast<unsigned>(up[1]->occ[x]) << 7;
            const bool here = !Ops::kDecoding && next < cells.size() && cells[next].row == row &&
                              cells[next].col == col;
            if constexpr (Ops::kSkipRuns) {
                if (ctx == 0 && !here) {
                    // Empty up to the next cell of this row, the first column whose context
                    // sees the next occupied pixel of the row above (two columns before it) or
                    // of the second row above (its own column); the cells left of this run are
                    // more than three columns back, or the context would not be 0.
                    auto end = static_cast<std::size_t>(columns + kPad);
                    if (next < cells.size() && cells[next].row == row)
                        end = std::min(end, static_cast<std::size_t>(cells[next].col + kPad));
                    const auto& o0 = up[0]->occupied;
                    while (up0_next < o0.size() && o0[up0_next] <= x + 2) ++up0_next;
                    if (up0_next < o0.size()) end = std::min<std::size_t>(end, o0[up0_next] - 2);
                    const auto& o1 = up[1]->occupied;
                    while (up1_next < o1.size() && o1[up1_next] <= x) ++up1_next;
                    if (up1_next < o1.size()) end = std::min<std::size_t>(end, o1[up1_next]);
                    ops.zeros(m.occupied[0], end - x);
                    col += static_cast<std::int32_t>(end - x) - 1;
                    continue;
                }
            }
            if (!ops.bit(m.occupied[ctx], here ? 1 : 0)) continue;
            std::size_t n = 1;
            if constexpr (!Ops::kDecoding) {
                while (next + n < cells.size() && cells[next + n].row == row &&
                       cells[next + n].col == col)
                    ++n;
            }
            const unsigned mctx = static_cast<unsigned>(cur->multi[x - 1]) |
                                  static_cast<unsigned>(up[0]->multi[x]) << 1;
            if (ops.bit(m.multi[mctx], n > 1 ? 1 : 0))
                n = 2 + ops.uint(m.extra_returns, static_cast<std::uint32_t>(n - 2));
            if (done + n > count)
                throw std::runtime_error("more cells than the " + std::to_string(count) +
                                         " the header states");
            const std::int32_t* up_here = nearest_up(up.data(), x);
            const Prediction p = predict(*cur, x, left_x, up_here, left_up, last_k, choice);
            const std::int32_t residual = ops.sint(m.residual[static_cast<std::size_t>(p.cls)],
                                                   Ops::kDecoding ? 0 : cells[next].k - p.value);
            // A damaged stream can decode any residual: range bins beyond ±2^26 (ranges far
            // outside 1 mm .. 10^6 m at any grid) are refused before the int32 sum could overflow.
            if constexpr (Ops::kDecoding) check_bin(std::int64_t{p.value} + residual);
            std::int32_t k = p.value + residual;
            choice.update(p, k);
            cur->occ[x] = 1;
            if constexpr (Ops::kSkipRuns) cur->occupied.push_back(static_cast<std::uint32_t>(x));
            cur->multi[x] = n > 1 ? 1 : 0;
            cur->k[x] = k;
            cur->residual[x] = residual;
            left_x = x;
            left_up = up_here;
            for (std::size_t i = 0; i < n; ++i) {
                if (i > 0) {
                    const std::uint32_t step =
                        Ops::kDecoding ? 0U
                                       : static_cast<std::uint32_t>(cells[next + i].k -
                                                                    cells[next + i - 1].k - 1);
                    const std::uint32_t inc = ops.uint(m.range_step, step);
                    if constexpr (Ops::kDecoding) check_bin(std::int64_t{k} + 1 + inc);
                    k += 1 + static_cast<std::int32_t>(inc);
                }
                if constexpr (Ops::kDecoding) out->push_back({row, col, k});
            }
            last_k = k;
            done += n;
            if constexpr (!Ops::kDecoding) next += n;
        }
    }
    if (done != count)
        throw std::runtime_error("decoded " + std::to_string(done) + " cells, the header states " +
                                 std::to_string(count));
}

}  // namespace

std::int32_t SphericalGrid::columns() const {
    return static_cast<std::int32_t>(std::ceil(2.0 * kPi / azimuth_step_rad));
}

std::int32_t SphericalGrid::rows() const {
    return static_cast<std::int32_t>(std::ceil(kPi / elevation_step_rad));
}

SphericalGrid make_grid(double alpha_rad, double angle_factor, double range_factor) {
    if (!(alpha_rad > 0.0 && angle_factor > 0.0 && range_factor > 0.0))
        throw std::invalid_argument("spherical grid: alpha and factors must be > 0");
    SphericalGrid g;
    g.azimuth_step_rad = angle_factor * alpha_rad;
    g.elevation_step_rad = angle_factor * alpha_rad;
    g.log_range_step = range_factor * std::tan(0.5 * alpha_rad);
    if (g.columns() > (1 << 24) || g.rows() > (1 << 23))
        throw std::invalid_argument("spherical grid: angular step " + std::to_string(alpha_rad) +
                                    " rad gives more than 2^24 columns");
    return g;
}

Cell cell_of(const Eigen::Vector3d& p, const SphericalGrid& grid) {
    const double range = std::max(p.norm(), kMinRange);
    const double az = std::atan2(p.y(), p.x());
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    Cell c;
    c.col = std::clamp(static_cast<std::int32_t>(std::floor((az + kPi) / grid.azimuth_step_rad)), 0,
                       grid.columns() - 1);
    c.row = std::clamp(
        static_cast<std::int32_t>(std::floor((el + 0.5 * kPi) / grid.elevation_step_rad)), 0,
        grid.rows() - 1);
    c.k = static_cast<std::int32_t>(std::lround(std::log(range) / grid.log_range_step));
    return c;
}

namespace {

// The angles and range of a cell's centre, and the centre from them: one definition for
// cell_center and cell_positions, so both give the same bits.
double row_elevation(std::int32_t row, const SphericalGrid& g) {
    return -0.5 * kPi + (row + 0.5) * g.elevation_step_rad;
}
double col_azimuth(std::int32_t col, const SphericalGrid& g) {
    return -kPi + (col + 0.5) * g.azimuth_step_rad;
}
double bin_range(std::int32_t k, const SphericalGrid& g) { return det_exp(k * g.log_range_step); }
Eigen::Vector3d center_from(double sin_el, double cos_el, double sin_az, double cos_az, double r) {
    return {r * cos_el * cos_az, r * cos_el * sin_az, r * sin_el};
}

}  // namespace

Eigen::Vector3d cell_center(const Cell& c, const SphericalGrid& grid) {
    double sin_el, cos_el, sin_az, cos_az;
    det_sincos(row_elevation(c.row, grid), sin_el, cos_el);
    det_sincos(col_azimuth(c.col, grid), sin_az, cos_az);
    return center_from(sin_el, cos_el, sin_az, cos_az, bin_range(c.k, grid));
}

QuantizedScan quantize_scan(const PointCloud& world_points,
                            const Eigen::Isometry3d& T_world_sensor,
                            const SphericalGrid& grid) {
    const Eigen::Isometry3d T_sensor_world = T_world_sensor.inverse();
    struct Item {
        Cell cell;
        std::uint32_t point;
    };
    std::vector<Item> items(world_points.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                              items[i] = {
                                  cell_of(T_sensor_world * world_points[i].cast<double>(), grid),
                                  static_cast<std::uint32_t>(i)};
                      });
    tbb::parallel_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
        return a.cell != b.cell ? a.cell < b.cell : a.point < b.point;
    });
    QuantizedScan q;
    q.cell_of_point.resize(items.size());
    for (std::size_t i = 0; i < items.size(); ++i) {
        if (i == 0 || items[i].cell != items[i - 1].cell) q.cells.push_back(items[i].cell);
        q.cell_of_point[items[i].point] = static_cast<std::uint32_t>(q.cells.size() - 1);
    }
    return q;
}

PointCloud cell_positions(std::span<const Cell> cells,
                          const Eigen::Isometry3d& T_world_sensor,
                          const SphericalGrid& grid) {
    PointCloud out(cells.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          // Rows and range bins repeat along a block: keep the last ones.
                          std::int32_t row = 0, k = 0;
                          bool fresh = true;
                          double sin_el = 0, cos_el = 0, range = 0;
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              const Cell& c = cells[i];
                              if (fresh || c.row != row) {
                                  row = c.row;
                                  det_sincos(row_elevation(row, grid), sin_el, cos_el);
                              }
                              if (fresh || c.k != k) {
                                  k = c.k;
                                  range = bin_range(k, grid);
                              }
                              fresh = false;
                              double sin_az, cos_az;
                              det_sincos(col_azimuth(c.col, grid), sin_az, cos_az);
                              out[i] = transform_fixed(
                                           T_world_sensor,
                                           center_from(sin_el, cos_el, sin_az, cos_az, range))
                                           .cast<float>();
                          }
                      });
    return out;
}

std::vector<std::uint8_t> encode_cells(std::span<const Cell> cells, const SphericalGrid& grid) {
    RangeEncoder enc;
    traverse(EncodeOps{enc}, grid, cells, nullptr, cells.size());
    return enc.finish();
}

namespace {

template <bool SkipRuns>
double count_bits(std::span<const Cell> cells,
                  const SphericalGrid& grid,
                  const std::atomic<double>* stop_above) {
    BitCounter counter;
    traverse(CountOps<SkipRuns>{counter, stop_above}, grid, cells, nullptr, cells.size());
    return counter.bits();
}

}  // namespace

double cells_cost_bits(std::span<const Cell> cells, const SphericalGrid& grid) {
    return count_bits<true>(cells, grid, nullptr);
}

double cells_cost_bits(std::span<const Cell> cells,
                       const SphericalGrid& grid,
                       const std::atomic<double>& stop_above) {
    return count_bits<true>(cells, grid, &stop_above);
}

double cells_cost_bits_every_pixel(std::span<const Cell> cells, const SphericalGrid& grid) {
    return count_bits<false>(cells, grid, nullptr);
}

std::vector<Cell> decode_cells(std::span<const std::uint8_t> bytes,
                               const SphericalGrid& grid,
                               std::size_t count) {
    RangeDecoder dec(bytes);
    std::vector<Cell> out;
    out.reserve(std::min<std::size_t>(count, std::size_t{1} << 20));  // count is untrusted
    traverse(DecodeOps{dec}, grid, {}, &out, count);
    if (dec.overrun()) throw std::runtime_error("stream ends before its cells");
    return out;
}

}  // namespace recur3d::codec
