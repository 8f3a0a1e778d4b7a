// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "sim/sim_scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <type_traits>
#include <variant>

namespace recur3d {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Parallel-ray threshold: below this |n·d| a ray counts as lying in the plane (a miss).
constexpr double kParallel = 1e-12;
// Node boxes are padded so that rounding in the slab test never culls a hit on their surface.
constexpr double kBoxPad = 1e-7;

Eigen::Vector3d world_up() { return Eigen::Vector3d::UnitZ(); }

// Slab test of one axis; false if the ray misses the slab. Handles d = 0 without 0·∞.
bool clip_slab(double o, double d, double lo, double hi, double& t0, double& t1) {
    if (d == 0.0) return o >= lo && o <= hi;
    double a = (lo - o) / d;
    double b = (hi - o) / d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    return t0 <= t1;
}

// Entry and exit distance of a ray through an axis-aligned box; false on a miss.
bool slab_interval(const Eigen::Vector3d& o,
                   const Eigen::Vector3d& d,
                   const Eigen::Vector3d& lo,
                   const Eigen::Vector3d& hi,
                   double& t0,
                   double& t1) {
    t0 = -kInf;
    t1 = kInf;
    for (int i = 0; i < 3; ++i) {
        if (!clip_slab(o[i], d[i], lo[i], hi[i], t0, t1)) return false;
    }
    return true;
}

double first_after(double t0, double t1, double t_min) {
    if (t0 > t_min) return t0;
    if (t1 > t_min) return t1;
    return kInf;
}

double hit_plane(const Eigen::Vector3d& n, double offset, const Ray& ray, double t_min) {
    const double denom = n.dot(ray.direction);
    if (std::abs(denom) < kParallel) return kInf;
    const double t = (offset - n.dot(ray.origin)) / denom;
    return t > t_min ? t : kInf;
}

struct Intersector {
    const Ray& ray;
    double t_min;

    double operator()(const Plane& p) const { return hit_plane(p.normal, p.offset_m, ray, t_min); }

    double operator()(const Quad& q) const {
        const Eigen::Vector3d n = q.u.cross(q.v);
        const double t = hit_plane(n, n.dot(q.center), ray, t_min);
        if (t == kInf) return kInf;
        const Eigen::Vector3d p = ray.origin + t * ray.direction - q.center;
        return std::abs(p.dot(q.u)) <= q.half_u_m && std::abs(p.dot(q.v)) <= q.half_v_m ? t : kInf;
    }

    double operator()(const Box& b) const {
        // linear() is orthogonal (a rotation, or a reflection from the builders), so its
        // transpose is its inverse and distances are preserved.
        const Eigen::Matrix3d Rt = b.T_world_box.linear().transpose();
        const Eigen::Vector3d o = Rt * (ray.origin - b.T_world_box.translation());
        const Eigen::Vector3d d = Rt * ray.direction;
        double t0 = 0.0;
        double t1 = 0.0;
        if (!slab_interval(o, d, -b.half_extent_m, b.half_extent_m, t0, t1)) return kInf;
        return first_after(t0, t1, t_min);
    }

    double operator()(const Cylinder& c) const {
        const Eigen::Matrix3d Rt = c.T_world_cylinder.linear().transpose();
        const Eigen::Vector3d o = Rt * (ray.origin - c.T_world_cylinder.translation());
        const Eigen::Vector3d d = Rt * ray.direction;
        const double half_h = 0.5 * c.height_m;
        const double r2 = c.radius_m * c.radius_m;
        double best = kInf;
        // Mantle: (ox + t dx)² + (oy + t dy)² = r², |oz + t dz| ≤ h/2.
        const double a = d.x() * d.x() + d.y() * d.y();
        if (a > 0.0) {
            const double b = o.x() * d.x() + o.y() * d.y();
            const double cc = o.x() * o.x() + o.y() * o.y() - r2;
            const double disc = b * b - a * cc;
            if (disc >= 0.0) {
                const double s = std::sqrt(disc);
                for (const double t : {(-b - s) / a, (-b + s) / a}) {
                    if (t > t_min && t < best && std::abs(o.z() + t * d.z()) <= half_h) best = t;
                }
            }
        }
        // Caps.
        if (d.z() != 0.0) {
            for (const double zc : {-half_h, half_h}) {
                const double t = (zc - o.z()) / d.z();
                if (t <= t_min || t >= best) continue;
                const double x = o.x() + t * d.x();
                const double y = o.y() + t * d.y();
                if (x * x + y * y <= r2) best = t;
            }
        }
        return best;
    }

    double operator()(const Sphere& s) const {
        const Eigen::Vector3d oc = ray.origin - s.center;
        const double b = oc.dot(ray.direction);
        const double c = oc.squaredNorm() - s.radius_m * s.radius_m;
        const double disc = b * b - c;
        if (disc < 0.0) return kInf;
        const double root = std::sqrt(disc);
        return first_after(-b - root, -b + root, t_min);
    }
};

struct Bounder {
    Eigen::AlignedBox3d operator()(const Plane&) const {
        return Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-kInf),
                                   Eigen::Vector3d::Constant(kInf));
    }
    Eigen::AlignedBox3d operator()(const Quad& q) const {
        Eigen::AlignedBox3d box;
        for (const double su : {-1.0, 1.0}) {
            for (const double sv : {-1.0, 1.0}) {
                box.extend(q.center + su * q.half_u_m * q.u + sv * q.half_v_m * q.v);
            }
        }
        return box;
    }
    Eigen::AlignedBox3d operator()(const Box& b) const {
        const Eigen::Vector3d extent = b.T_world_box.linear().cwiseAbs() * b.half_extent_m;
        const Eigen::Vector3d c = b.T_world_box.translation();
        return Eigen::AlignedBox3d(c - extent, c + extent);
    }
    Eigen::AlignedBox3d operator()(const Cylinder& c) const {
        const Eigen::Vector3d axis = c.T_world_cylinder.linear().col(2);
        Eigen::Vector3d extent;
        for (int i = 0; i < 3; ++i) {
            const double sin_i = std::sqrt(std::max(0.0, 1.0 - axis[i] * axis[i]));
            extent[i] = std::abs(axis[i]) * 0.5 * c.height_m + c.radius_m * sin_i;
        }
        const Eigen::Vector3d center = c.T_world_cylinder.translation();
        return Eigen::AlignedBox3d(center - extent, center + extent);
    }
    Eigen::AlignedBox3d operator()(const Sphere& s) const {
        return Eigen::AlignedBox3d(s.center.array() - s.radius_m, s.center.array() + s.radius_m);
    }
};

// Entry distance of a ray into a node box, or +inf.
double box_entry(const Eigen::AlignedBox3d& box, const Ray& ray) {
    double t0 = 0.0;
    double t1 = 0.0;
    if (!slab_interval(ray.origin, ray.direction, box.min(), box.max(), t0, t1)) return kInf;
    if (t1 < 0.0) return kInf;
    return std::max(t0, 0.0);
}

// A frame whose columns are `a`, `b` and a × b: right-handed for orthonormal a, b.
Eigen::Matrix3d frame_from(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Eigen::Matrix3d r;
    r.col(0) = a;
    r.col(1) = b;
    r.col(2) = a.cross(b);
    return r;
}

// Box in a local frame (columns x, y, z of `frame` at `origin`) over [lo, hi] of local coords.
Box local_box(const Eigen::Vector3d& origin,
              const Eigen::Matrix3d& frame,
              const Eigen::Vector3d& lo,
              const Eigen::Vector3d& hi) {
    Box b;
    b.T_world_box.linear() = frame;
    b.T_world_box.translation() = origin + frame * (0.5 * (lo + hi));
    b.half_extent_m = 0.5 * (hi - lo).cwiseAbs();
    return b;
}

Eigen::Matrix3d yaw_frame(double yaw_rad) {
    return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace

Box make_box(const Eigen::Vector3d& corner_a, const Eigen::Vector3d& corner_b) {
    Box b;
    b.T_world_box.translation() = 0.5 * (corner_a + corner_b);
    b.half_extent_m = 0.5 * (corner_b - corner_a).cwiseAbs();
    return b;
}

Box make_box(const Eigen::Vector3d& center, const Eigen::Vector3d& size_m, double yaw_rad) {
    Box b;
    b.T_world_box.linear() = yaw_frame(yaw_rad);
    b.T_world_box.translation() = center;
    b.half_extent_m = 0.5 * size_m;
    return b;
}

Cylinder make_cylinder(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double radius_m) {
    const Eigen::Vector3d axis = p1 - p0;
    const double length = axis.norm();
    if (!(length > 0.0)) throw std::invalid_argument("make_cylinder: p0 and p1 must differ");
    Cylinder c;
    c.T_world_cylinder.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length)
            .toRotationMatrix();
    c.T_world_cylinder.translation() = 0.5 * (p0 + p1);
    c.radius_m = radius_m;
    c.height_m = length;
    return c;
}

Quad make_quad(const Eigen::Vector3d& corner,
               const Eigen::Vector3d& e1,
               const Eigen::Vector3d& e2) {
    Quad q;
    q.center = corner + 0.5 * (e1 + e2);
    q.half_u_m = 0.5 * e1.norm();
    q.half_v_m = 0.5 * e2.norm();
    if (!(q.half_u_m > 0.0) || !(q.half_v_m > 0.0)) {
        throw std::invalid_argument("make_quad: edges must have non-zero length");
    }
    q.u = e1.normalized();
    q.v = (e2 - e2.dot(q.u) * q.u).normalized();
    return q;
}

double intersect(const Primitive& primitive, const Ray& ray, double t_min) {
    return std::visit(Intersector{ray, t_min}, primitive);
}

Eigen::AlignedBox3d bounds(const Primitive& primitive) { return std::visit(Bounder{}, primitive); }

RayCaster::RayCaster(const Scene& scene) : primitives_(scene.primitives) {
    std::vector<Eigen::Vector3d> centroids(primitives_.size());
    boxes_.resize(primitives_.size());
    for (std::uint32_t i = 0; i < primitives_.size(); ++i) {
        if (std::holds_alternative<Plane>(primitives_[i])) {
            unbounded_.push_back(i);
            continue;
        }
        boxes_[i] = bounds(primitives_[i]);
        boxes_[i].min().array() -= kBoxPad;
        boxes_[i].max().array() += kBoxPad;
        centroids[i] = boxes_[i].center();
        order_.push_back(i);
    }
    if (!order_.empty()) {
        nodes_.reserve(2 * order_.size());
        build(0, static_cast<std::uint32_t>(order_.size()), centroids);
    }
}

std::uint32_t RayCaster::build(std::uint32_t begin,
                               std::uint32_t end,
                               const std::vector<Eigen::Vector3d>& centroids) {
    constexpr std::uint32_t kLeafSize = 4;
    const auto node = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    Eigen::AlignedBox3d box;
    Eigen::AlignedBox3d centre_box;
    for (std::uint32_t i = begin; i < end; ++i) {
        box.extend(boxes_[order_[i]]);
        centre_box.extend(centroids[order_[i]]);
    }
    nodes_[node].box = box;
    if (end - begin <= kLeafSize) {
        nodes_[node].first = begin;
        nodes_[node].count = end - begin;
        return node;
    }
    // Median split on the widest centroid axis; ties broken by index so the tree is the same
    // on every run and platform.
    Eigen::Index axis = 0;
    centre_box.sizes().maxCoeff(&axis);
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](std::uint32_t a, std::uint32_t b) {
                         const double ca = centroids[a][axis];
                         const double cb = centroids[b][axis];
                         return ca < cb || (ca == cb && a < b);
                     });
    const std::uint32_t left = build(begin, mid, centroids);
    const std::uint32_t right = build(mid, end, centroids);
    nodes_[node].first = left;
    nodes_[node].right = right;
    nodes_[node].count = 0;
    return node;
}

RayHit RayCaster::cast(const Ray& ray, double t_max) const {
    RayHit best;
    best.t = t_max;
    bool found = false;
    const auto consider = [&](std::uint32_t index) {
        const double t = intersect(primitives_[index], ray);
        if (t < best.t || (found && t == best.t && index < best.primitive)) {
            best.t = t;
            best.primitive = index;
            found = true;
        }
    };
    for (const std::uint32_t i : unbounded_) consider(i);
    if (!nodes_.empty()) {
        std::array<std::uint32_t, 64> stack{};
        std::size_t top = 0;
        stack[top++] = 0;
        while (top > 0) {
            const Node& n = nodes_[stack[--top]];
            // ">" not ">=": a node starting exactly at the best distance may hold an equal hit
            // with a lower index.
            if (box_entry(n.box, ray) > best.t) continue;
            if (n.count > 0) {
                for (std::uint32_t k = n.first; k < n.first + n.count; ++k) consider(order_[k]);
                continue;
            }
            // Visit the nearer child first (pushed last) so that the far one is culled more often.
            const double tl = box_entry(nodes_[n.first].box, ray);
            const double tr = box_entry(nodes_[n.right].box, ray);
            if (tl <= tr) {
                stack[top++] = n.right;
                stack[top++] = n.first;
            } else {
                stack[top++] = n.first;
                stack[top++] = n.right;
            }
        }
    }
    if (!found) return RayHit{};
    return best;
}

RayHit cast_brute_force(const Scene& scene, const Ray& ray, double t_max) {
    RayHit best;
    bool found = false;
    for (std::uint32_t i = 0; i < scene.primitives.size(); ++i) {
        const double t = intersect(scene.primitives[i], ray);
        if (t < t_max && t < best.t) {
            best.t = t;
            best.primitive = i;
            found = true;
        }
    }
    return found ? best : RayHit{};
}

// ---- Builders ----

void add_wall_with_openings(Scene& scene,
                            const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& along,
                            const Eigen::Vector3d& outward,
                            double length_m,
                            double height_m,
                            const std::vector<Opening>& openings,
                            double depth_m) {
    const Eigen::Vector3d up = world_up();
    const auto at = [&](double s, double z) -> Eigen::Vector3d {
        return origin + s * along + z * up;
    };
    const auto add_face = [&](double s0, double s1, double z0, double z1) {
        if (s1 - s0 > 1e-9 && z1 - z0 > 1e-9) {
            scene.add(make_quad(at(s0, z0), (s1 - s0) * along, (z1 - z0) * up));
        }
    };
    // Openings form columns: those sharing [s0, s1] are stacked; columns must not overlap.
    std::vector<Opening> sorted = openings;
    std::sort(sorted.begin(), sorted.end(), [](const Opening& a, const Opening& b) {
        return a.s0_m < b.s0_m || (a.s0_m == b.s0_m && a.z0_m < b.z0_m);
    });
    double s_done = 0.0;
    for (std::size_t i = 0; i < sorted.size();) {
        const double s0 = sorted[i].s0_m;
        const double s1 = sorted[i].s1_m;
        if (s0 < s_done - 1e-9 || s1 <= s0 || s1 > length_m + 1e-9) {
            throw std::invalid_argument(
                "add_wall_with_openings: openings overlap or leave the wall");
        }
        add_face(s_done, s0, 0.0, height_m);
        double z_done = 0.0;
        for (; i < sorted.size() && sorted[i].s0_m == s0 && sorted[i].s1_m == s1; ++i) {
            const Opening& o = sorted[i];
            if (o.z0_m < z_done - 1e-9 || o.z1_m <= o.z0_m || o.z1_m > height_m + 1e-9) {
                throw std::invalid_argument("add_wall_with_openings: openings overlap vertically");
            }
            add_face(s0, s1, z_done, o.z0_m);
            // The recess: back face, then the reveals left, right, bottom, top.
            const Eigen::Vector3d back = -depth_m * outward;
            scene.add(make_quad(at(s0, o.z0_m) + back, (s1 - s0) * along, (o.z1_m - o.z0_m) * up));
            scene.add(make_quad(at(s0, o.z0_m), back, (o.z1_m - o.z0_m) * up));
            scene.add(make_quad(at(s1, o.z0_m), back, (o.z1_m - o.z0_m) * up));
            scene.add(make_quad(at(s0, o.z0_m), (s1 - s0) * along, back));
            scene.add(make_quad(at(s0, o.z1_m), (s1 - s0) * along, back));
            z_done = o.z1_m;
        }
        add_face(s0, s1, z_done, height_m);
        s_done = s1;
    }
    add_face(s_done, length_m, 0.0, height_m);
}

void add_door_frame(Scene& scene,
                    const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& along,
                    const Eigen::Vector3d& outward,
                    const Opening& door,
                    double frame_m,
                    double proud_m,
                    double depth_m) {
    // Local coordinates (s along the wall, o out of it, z up); frame_from(along, outward) has a
    // third column ±z, and a box is symmetric, so only the extents' order matters.
    const Eigen::Matrix3d frame = frame_from(along, outward);
    const double zsign = frame.col(2).dot(world_up()) >= 0.0 ? 1.0 : -1.0;
    const auto box = [&](double s0, double s1, double o0, double o1, double z0, double z1) {
        scene.add(local_box(origin, frame, {s0, o0, zsign * z0}, {s1, o1, zsign * z1}));
    };
    const double top = door.z1_m + frame_m;
    box(door.s0_m - frame_m, door.s0_m, 0.0, proud_m, door.z0_m, top);  // jambs
    box(door.s1_m, door.s1_m + frame_m, 0.0, proud_m, door.z0_m, top);
    box(door.s0_m, door.s1_m, 0.0, proud_m, door.z1_m, top);  // lintel
    // Lever handle on the leaf, near the far jamb, at 1.05 m.
    const double hs = door.s1_m - 0.09;
    const double hz = door.z0_m + 1.05;
    const Eigen::Vector3d leaf = origin + hs * along + hz * world_up() - depth_m * outward;
    scene.add(make_cylinder(leaf, leaf + 0.06 * outward, 0.012));
    box(hs - 0.13, hs + 0.01, -depth_m + 0.05, -depth_m + 0.07, hz - 0.01, hz + 0.01);
}

void add_chair(Scene& scene, const Eigen::Vector3d& position, double yaw_rad) {
    const Eigen::Matrix3d r = yaw_frame(yaw_rad);
    const auto p = [&](double x, double y, double z) -> Eigen::Vector3d {
        return position + r * Eigen::Vector3d(x, y, z);
    };
    constexpr double kHalf = 0.22;
    constexpr double kSeat = 0.45;
    scene.add(local_box(position, r, {-kHalf, -kHalf, kSeat - 0.04}, {kHalf, kHalf, kSeat}));
    for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {-1.0, 1.0}) {
            const double x = sx * (kHalf - 0.03);
            const double y = sy * (kHalf - 0.03);
            scene.add(make_cylinder(p(x, y, 0.0), p(x, y, kSeat - 0.04), 0.015));
        }
        // Back posts rise from the rear legs.
        scene.add(make_cylinder(p(-kHalf + 0.03, sx * (kHalf - 0.03), kSeat),
                                p(-kHalf + 0.03, sx * (kHalf - 0.03), 0.62), 0.015));
    }
    scene.add(local_box(position, r, {-kHalf, -kHalf, 0.62}, {-kHalf + 0.035, kHalf, 0.9}));
}

void add_person(Scene& scene, const Eigen::Vector3d& position, double yaw_rad) {
    const Eigen::Matrix3d r = yaw_frame(yaw_rad);
    const auto p = [&](double x, double y, double z) -> Eigen::Vector3d {
        return position + r * Eigen::Vector3d(x, y, z);
    };
    for (const double side : {-1.0, 1.0}) {
        scene.add(make_cylinder(p(0.0, side * 0.1, 0.07), p(0.0, side * 0.1, 0.88), 0.07));  // leg
        scene.add(local_box(position, r, {-0.06, side * 0.1 - 0.05, 0.0},
                            {0.2, side * 0.1 + 0.05, 0.07}));  // shoe
        scene.add(Sphere{p(0.0, side * 0.22, 1.40), 0.06});    // shoulder
        scene.add(make_cylinder(p(0.0, side * 0.23, 1.40), p(0.03, side * 0.25, 0.82), 0.045));
        scene.add(Sphere{p(0.03, side * 0.25, 0.78), 0.05});  // hand
    }
    scene.add(make_cylinder(p(0.0, 0.0, 0.85), p(0.0, 0.0, 1.45), 0.17));   // torso
    scene.add(make_cylinder(p(0.0, 0.0, 1.44), p(0.0, 0.0, 1.56), 0.055));  // neck
    scene.add(Sphere{p(0.01, 0.0, 1.67), 0.11});                            // head
}

void add_tree(Scene& scene,
              const Eigen::Vector3d& base,
              double trunk_radius_m,
              double height_m,
              double crown_radius_m) {
    scene.add(make_cylinder(base, base + Eigen::Vector3d(0.0, 0.0, height_m), trunk_radius_m));
    scene.add(
        Sphere{base + Eigen::Vector3d(0.0, 0.0, height_m + 0.7 * crown_radius_m), crown_radius_m});
}

void add_car(Scene& scene, const Eigen::Vector3d& position, double yaw_rad) {
    const Eigen::Matrix3d r = yaw_frame(yaw_rad);
    scene.add(local_box(position, r, {-2.15, -0.9, 0.3}, {2.15, 0.9, 1.0}));  // body
    scene.add(local_box(position, r, {-1.3, -0.8, 1.0}, {0.9, 0.8, 1.5}));    // cabin
    for (const double sx : {-1.35, 1.35}) {
        for (const double sy : {-1.0, 1.0}) {
            const Eigen::Vector3d c = position + r * Eigen::Vector3d(sx, sy * 0.8, 0.32);
            const Eigen::Vector3d half_width = r * Eigen::Vector3d(0.0, 0.11, 0.0);
            scene.add(make_cylinder(c - half_width, c + half_width, 0.32));
        }
    }
}

void add_lamp_post(Scene& scene, const Eigen::Vector3d& base, double yaw_rad) {
    const Eigen::Matrix3d r = yaw_frame(yaw_rad);
    scene.add(make_cylinder(base, base + Eigen::Vector3d(0.0, 0.0, 5.0), 0.07));
    scene.add(local_box(base, r, {0.0, -0.03, 4.85}, {1.0, 0.03, 4.91}));    // arm
    scene.add(local_box(base, r, {0.75, -0.15, 4.72}, {1.25, 0.15, 4.85}));  // lamp head
}

void add_building(
    Scene& scene, double x0, double y0, double x1, double y1, int floors, double window_spacing_m) {
    constexpr double kStorey = 3.5;
    constexpr double kWindowW = 1.2;
    constexpr double kWindowH = 1.5;
    constexpr double kSill = 0.9;
    constexpr double kRecess = 0.15;
    const double height = kStorey * floors;
    // Corners in counter-clockwise order; the façade between corner k and k+1 looks outward.
    const std::array<Eigen::Vector3d, 4> corners = {
        Eigen::Vector3d(x0, y0, 0.0), {x1, y0, 0.0}, {x1, y1, 0.0}, {x0, y1, 0.0}};
    for (std::size_t k = 0; k < 4; ++k) {
        const Eigen::Vector3d& a = corners[k];
        const Eigen::Vector3d& b = corners[(k + 1) % 4];
        const double length = (b - a).norm();
        const Eigen::Vector3d along = (b - a) / length;
        const Eigen::Vector3d outward = along.cross(world_up());
        const int columns = static_cast<int>(std::floor((length - 1.0) / window_spacing_m));
        const double margin = 0.5 * (length - columns * window_spacing_m);
        std::vector<Opening> windows;
        for (int c = 0; c < columns; ++c) {
            const double s0 = margin + (c + 0.5) * window_spacing_m - 0.5 * kWindowW;
            for (int f = 0; f < floors; ++f) {
                const double z0 = f * kStorey + kSill;
                windows.push_back({s0, s0 + kWindowW, z0, z0 + kWindowH});
            }
        }
        add_wall_with_openings(scene, a, along, outward, length, height, windows, kRecess);
    }
    scene.add(make_quad({x0, y0, height}, {x1 - x0, 0.0, 0.0}, {0.0, y1 - y0, 0.0}));
}

Scene make_corridor(const CorridorSpec& spec) {
    Scene scene;
    const double L = spec.length_m;
    const double hw = 0.5 * spec.width_m;
    const double H = spec.height_m;
    scene.add(make_quad({0.0, -hw, 0.0}, {L, 0.0, 0.0}, {0.0, spec.width_m, 0.0}));  // floor
    scene.add(make_quad({0.0, -hw, H}, {L, 0.0, 0.0}, {0.0, spec.width_m, 0.0}));    // ceiling
    scene.add(make_quad({0.0, -hw, 0.0}, {0.0, spec.width_m, 0.0}, {0.0, 0.0, H}));  // end walls
    scene.add(make_quad({L, -hw, 0.0}, {0.0, spec.width_m, 0.0}, {0.0, 0.0, H}));
    constexpr double kFrame = 0.07;
    constexpr double kProud = 0.025;
    // Wall 0 at y = +hw faces −y; wall 1 at y = −hw faces +y; both run along +x from x = 0.
    const std::array<Eigen::Vector3d, 2> origins = {Eigen::Vector3d(0.0, hw, 0.0),
                                                    Eigen::Vector3d(0.0, -hw, 0.0)};
    const std::array<Eigen::Vector3d, 2> outwards = {-Eigen::Vector3d::UnitY(),
                                                     Eigen::Vector3d::UnitY()};
    const Eigen::Vector3d along = Eigen::Vector3d::UnitX();
    for (std::size_t w = 0; w < 2; ++w) {
        std::vector<Opening> doors;
        // Doors alternate between the walls, so each wall has one every 2·door_spacing.
        const double step = 2.0 * spec.door_spacing_m;
        for (double s = spec.first_door_m + static_cast<double>(w) * spec.door_spacing_m;
             s + spec.door_width_m + kFrame < L - 0.3; s += step) {
            doors.push_back({s, s + spec.door_width_m, 0.0, spec.door_height_m});
        }
        add_wall_with_openings(scene, origins[w], along, outwards[w], L, H, doors,
                               spec.door_recess_m);
        for (const Opening& d : doors) {
            add_door_frame(scene, origins[w], along, outwards[w], d, kFrame, kProud,
                           spec.door_recess_m);
        }
        // Pillars midway between two doors of the same wall, every pillar_every_m or so.
        if (spec.pillar_every_m > 0.0 && doors.size() >= 2) {
            const auto every =
                static_cast<std::size_t>(std::max(1.0, std::round(spec.pillar_every_m / step)));
            for (std::size_t k = 0; k + 1 < doors.size(); k += every) {
                const double s = 0.5 * (doors[k].s1_m + doors[k + 1].s0_m);
                const Eigen::Vector3d base = origins[w] + s * along;
                const Box pillar =
                    make_box(base - 0.2 * along, base + 0.2 * along + 0.28 * outwards[w] +
                                                     H * Eigen::Vector3d::UnitZ());
                scene.add(pillar);
            }
        }
    }
    // Ceiling lamps along the centre line.
    for (double x = 1.5; x + 1.2 < L; x += 2.5) {
        scene.add(make_box(Eigen::Vector3d(x, -0.15, H - 0.06), Eigen::Vector3d(x + 1.2, 0.15, H)));
    }
    return scene;
}

Scene translated(const Scene& scene, const Eigen::Vector3d& offset) {
    Scene out;
    out.primitives.reserve(scene.primitives.size());
    const Eigen::Translation3d move(offset);
    for (const Primitive& p : scene.primitives) {
        out.primitives.push_back(std::visit(
            [&](auto q) -> Primitive {
                using T = decltype(q);
                if constexpr (std::is_same_v<T, Plane>) {
                    q.offset_m += q.normal.dot(offset);
                } else if constexpr (std::is_same_v<T, Quad> || std::is_same_v<T, Sphere>) {
                    q.center += offset;
                } else if constexpr (std::is_same_v<T, Box>) {
                    q.T_world_box = move * q.T_world_box;
                } else {
                    q.T_world_cylinder = move * q.T_world_cylinder;
                }
                return q;
            },
            p));
    }
    return out;
}

void add_office(
    Scene& scene, double x0, double y0, double x1, double y1, double floor_z, double height_m) {
    const double w = x1 - x0;
    const double d = y1 - y0;
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    scene.add(make_quad({x0, y0, floor_z}, {w, 0.0, 0.0}, {0.0, d, 0.0}));             // floor
    scene.add(make_quad({x0, y0, floor_z + height_m}, {w, 0.0, 0.0}, {0.0, d, 0.0}));  // ceiling
    scene.add(make_quad({x0, y1, floor_z}, {w, 0.0, 0.0}, height_m * z));              // back wall
    scene.add(make_quad({x0, y0, floor_z}, {0.0, d, 0.0}, height_m * z));              // side walls
    scene.add(make_quad({x1, y0, floor_z}, {0.0, d, 0.0}, height_m * z));
    // The door wall (y = y0, facing +y into the room) with one framed door near its left end.
    const Eigen::Vector3d origin(x0, y0, floor_z);
    const Eigen::Vector3d along = Eigen::Vector3d::UnitX();
    const Opening door{0.6, 1.5, 0.0, 2.05};
    add_wall_with_openings(scene, origin, along, Eigen::Vector3d::UnitY(), w, height_m, {door},
                           0.12);
    add_door_frame(scene, origin, along, Eigen::Vector3d::UnitY(), door, 0.07, 0.025, 0.12);
    // Desks in rows (top and four legs), a chair behind each; shelves along the back wall.
    const double half_pi = std::numbers::pi / 2.0;
    for (double y = y0 + 1.8; y + 1.2 < y1; y += 2.4) {
        for (double x = x0 + 1.0; x + 1.6 < x1; x += 2.2) {
            scene.add(make_box(Eigen::Vector3d(x, y, floor_z + 0.72),
                               Eigen::Vector3d(x + 1.4, y + 0.7, floor_z + 0.75)));
            for (const double lx : {x + 0.05, x + 1.3})
                for (const double ly : {y + 0.05, y + 0.6})
                    scene.add(make_box(Eigen::Vector3d(lx, ly, floor_z),
                                       Eigen::Vector3d(lx + 0.05, ly + 0.05, floor_z + 0.72)));
            add_chair(scene, {x + 0.7, y - 0.35, floor_z}, half_pi);
        }
    }
    for (double x = x0 + 0.4; x + 0.9 < x1; x += 1.0) {
        scene.add(make_box(Eigen::Vector3d(x, y1 - 0.4, floor_z),
                           Eigen::Vector3d(x + 0.9, y1, floor_z + 1.9)));
    }
}

}  // namespace recur3d
