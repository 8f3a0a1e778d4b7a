// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <variant>
#include <vector>

namespace recur3d {

/// A ray o + t·d for t > 0; d must be a unit vector (t is then a distance in metres).
struct Ray {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();      ///< world frame, metres
    Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit length
};

/// Infinite plane {x : n·x = offset}.
struct Plane {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit length
    double offset_m = 0.0;                              ///< n·x for the points of the plane
};

/// Rectangle centre ± a·u ± b·v (u ⊥ v, both unit); one-sided normals are not modelled.
struct Quad {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< metres
    Eigen::Vector3d u = Eigen::Vector3d::UnitX();      ///< first edge direction, unit
    Eigen::Vector3d v = Eigen::Vector3d::UnitY();      ///< second edge direction, unit, ⊥ u
    double half_u_m = 0.5;                             ///< half extent along u, > 0
    double half_v_m = 0.5;                             ///< half extent along v, > 0
};

/// Solid box with a pose: the box's centre is T_world_box's origin, its axes are the frame's.
struct Box {
    Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();
    Eigen::Vector3d half_extent_m = Eigen::Vector3d::Constant(0.5);  ///< > 0 per axis
};

/// Solid capped cylinder around the local z axis, z ∈ [−h/2, h/2], centred at the frame origin.
struct Cylinder {
    Eigen::Isometry3d T_world_cylinder = Eigen::Isometry3d::Identity();
    double radius_m = 0.5;  ///< > 0
    double height_m = 1.0;  ///< full length along the axis, > 0
};

/// Solid sphere.
struct Sphere {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< metres
    double radius_m = 0.5;                             ///< > 0
};

/// Any primitive of a scene.
using Primitive = std::variant<Plane, Quad, Box, Cylinder, Sphere>;

/// Axis-aligned box from two corners (any order).
Box make_box(const Eigen::Vector3d& corner_a, const Eigen::Vector3d& corner_b);
/// Box of the given full size centred at `center`, turned by yaw_rad about world z.
Box make_box(const Eigen::Vector3d& center, const Eigen::Vector3d& size_m, double yaw_rad);
/// Capped cylinder whose axis runs from p0 to p1 (p0 ≠ p1).
Cylinder make_cylinder(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double radius_m);
/// Rectangle with corner `corner` spanned by the edge vectors e1 and e2 (orthogonal).
Quad make_quad(const Eigen::Vector3d& corner, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2);

/// Distance t > t_min to the nearest intersection of the ray with the primitive's surface, or
/// +infinity if there is none. From inside a solid the exit point is found. A ray lying in a
/// plane or quad misses it; a ray tangent to a sphere or cylinder hits at the tangent point.
double intersect(const Primitive& primitive, const Ray& ray, double t_min = 1e-9);

/// Axis-aligned bounds of a primitive; infinite for planes.
Eigen::AlignedBox3d bounds(const Primitive& primitive);

/// A scene: the union of its primitives.
struct Scene {
    std::vector<Primitive> primitives;
    /// Appends a primitive.
    template <class P>
    void add(const P& primitive) {
        primitives.emplace_back(primitive);
    }
    /// Appends all primitives of another scene.
    void append(const Scene& other) {
        primitives.insert(primitives.end(), other.primitives.begin(), other.primitives.end());
    }
};

/// The nearest hit of a ray.
struct RayHit {
    double t = std::numeric_limits<double>::infinity();  ///< distance, metres; inf = no hit
    std::uint32_t primitive = 0;                         ///< index into Scene::primitives
    bool hit() const { return t < std::numeric_limits<double>::infinity(); }
};

/// A bounding volume hierarchy over a scene's bounded primitives (planes are tested always).
/// Built once; cast() is const and may run concurrently. Equal hit distances resolve to the
/// lower primitive index, so results equal brute force exactly.
class RayCaster {
public:
    explicit RayCaster(const Scene& scene);

    /// Nearest hit with t_min < t < t_max.
    RayHit cast(const Ray& ray, double t_max = std::numeric_limits<double>::infinity()) const;

    /// Number of BVH nodes (for tests).
    std::size_t node_count() const { return nodes_.size(); }

private:
    struct Node {
        Eigen::AlignedBox3d box;
        std::uint32_t first = 0;  // leaf: first index into order_; inner: left child
        std::uint32_t count = 0;  // leaf: primitive count; 0 = inner node
        std::uint32_t right = 0;  // inner: right child
    };
    std::uint32_t build(std::uint32_t begin,
                        std::uint32_t end,
                        const std::vector<Eigen::Vector3d>& centroids);

    std::vector<Primitive> primitives_;
    std::vector<Eigen::AlignedBox3d> boxes_;
    std::vector<std::uint32_t> order_;      // bounded primitive indices, leaf-contiguous
    std::vector<std::uint32_t> unbounded_;  // planes
    std::vector<Node> nodes_;
};

/// Brute-force nearest hit over all primitives (the slow reference for tests).
RayHit cast_brute_force(const Scene& scene,
                        const Ray& ray,
                        double t_max = std::numeric_limits<double>::infinity());

// ---- Scene builders. World frame: z up, metres. ----

/// A wall in the plane through `origin` spanned by `along` (unit, horizontal) and world z,
/// `length_m` long and `height_m` high, with rectangular openings recessed `depth_m` behind the
/// face (the face looks along `outward`). Each opening gets a back face (door leaf, window
/// pane) and four reveals, so that the recess is closed.
struct Opening {
    double s0_m = 0.0;  ///< start along the wall, metres from origin
    double s1_m = 0.0;  ///< end along the wall, > s0_m
    double z0_m = 0.0;  ///< bottom above origin
    double z1_m = 0.0;  ///< top above origin, > z0_m
};
/// Appends the wall with its recessed openings (openings must not overlap).
void add_wall_with_openings(Scene& scene,
                            const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& along,
                            const Eigen::Vector3d& outward,
                            double length_m,
                            double height_m,
                            const std::vector<Opening>& openings,
                            double depth_m);

/// Door frame: two jambs and a lintel of width `frame_m` standing `proud_m` out of the wall
/// around an opening (same wall parameters as add_wall_with_openings), and a handle.
void add_door_frame(Scene& scene,
                    const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& along,
                    const Eigen::Vector3d& outward,
                    const Opening& door,
                    double frame_m,
                    double proud_m,
                    double depth_m);

/// A chair standing on z = floor_z at `position` (seat centre), turned by yaw_rad (its back
/// lies toward −x of its own frame): seat, back rest, four legs.
void add_chair(Scene& scene, const Eigen::Vector3d& position, double yaw_rad);

/// A standing person, feet on z = position.z(), facing yaw_rad: legs, torso, arms, neck, head.
void add_person(Scene& scene, const Eigen::Vector3d& position, double yaw_rad);

/// A tree: trunk cylinder and spherical crown; `height_m` is the trunk height.
void add_tree(Scene& scene,
              const Eigen::Vector3d& base,
              double trunk_radius_m,
              double height_m,
              double crown_radius_m);

/// A car standing on the ground at `position` (centre of the footprint), heading yaw_rad:
/// body, cabin and four wheels.
void add_car(Scene& scene, const Eigen::Vector3d& position, double yaw_rad);

/// A lamp post: pole, arm and lamp head.
void add_lamp_post(Scene& scene, const Eigen::Vector3d& base, double yaw_rad);

/// A building: a box footprint [x0,x1]×[y0,y1], `floors` storeys of 3.5 m, windows in a regular
/// grid recessed 0.15 m on all four façades, flat roof.
void add_building(
    Scene& scene, double x0, double y0, double x1, double y1, int floors, double window_spacing_m);

/// The corridor of one floor of an office building along +x from x = 0 to length_m, walls at
/// y = ±width_m/2, floor z = 0, ceiling z = height_m, end walls; doors (recessed, with frames)
/// every door_spacing_m on alternating sides, pillars at every third door, ceiling lamps.
struct CorridorSpec {
    double length_m = 40.0;        ///< > 0
    double width_m = 2.4;          ///< > 0
    double height_m = 2.7;         ///< > 0
    double door_spacing_m = 4.0;   ///< > door width
    double first_door_m = 2.0;     ///< x of the first door's start
    double door_width_m = 0.9;     ///< opening width
    double door_height_m = 2.05;   ///< opening height
    double door_recess_m = 0.12;   ///< depth of the door leaf behind the wall face
    double pillar_every_m = 12.0;  ///< pillar spacing along each wall; 0 = none
};
/// Builds the corridor (walls, floor, ceiling, doors, frames, pillars, lamps).
Scene make_corridor(const CorridorSpec& spec);

/// The scene moved by `offset` (every primitive translated; planes keep their normal).
Scene translated(const Scene& scene, const Eigen::Vector3d& offset);

/// An office: floor, ceiling and four walls around [x0,x1]×[y0,y1] from z = floor_z, height_m
/// high, a door (recessed, framed) in the wall at y0, with desks, chairs and shelves in rows.
void add_office(
    Scene& scene, double x0, double y0, double x1, double y1, double floor_z, double height_m);

}  // namespace recur3d
