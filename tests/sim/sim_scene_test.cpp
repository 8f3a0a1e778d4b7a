// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "sim/sim_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace recur3d {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Ray ray(Eigen::Vector3d o, Eigen::Vector3d d) { return Ray{o, d.normalized()}; }

TEST(SimScene, PlaneHitParallelAndBehind) {
    const Plane ground{Eigen::Vector3d::UnitZ(), 0.0};
    EXPECT_DOUBLE_EQ(intersect(ground, ray({1, 2, 5}, {0, 0, -1})), 5.0);
    // 45° down from height 2: the hit is 2·√2 away.
    EXPECT_NEAR(intersect(ground, ray({0, 0, 2}, {1, 0, -1})), 2.0 * std::sqrt(2.0), 1e-12);
    EXPECT_EQ(intersect(ground, ray({0, 0, 2}, {1, 0, 0})), kInf);  // parallel
    EXPECT_EQ(intersect(ground, ray({0, 0, 0}, {1, 0, 0})), kInf);  // lying in the plane
    EXPECT_EQ(intersect(ground, ray({0, 0, 2}, {0, 0, 1})), kInf);  // plane behind the ray
    const Plane offset{Eigen::Vector3d::UnitX(), 3.0};              // x = 3
    EXPECT_DOUBLE_EQ(intersect(offset, ray({-1, 0, 0}, {1, 0, 0})), 4.0);
}

TEST(SimScene, QuadInsideOutsideEdgeAndGrazing) {
    // Square x ∈ [0, 2], y ∈ [0, 1] at z = 0.
    const Quad q = make_quad({0, 0, 0}, {2, 0, 0}, {0, 1, 0});
    EXPECT_DOUBLE_EQ(intersect(q, ray({1.5, 0.5, 3}, {0, 0, -1})), 3.0);
    EXPECT_DOUBLE_EQ(intersect(q, ray({1.5, 0.5, -3}, {0, 0, 1})), 3.0);  // two-sided
    EXPECT_EQ(intersect(q, ray({2.5, 0.5, 3}, {0, 0, -1})), kInf);        // beside it
    EXPECT_DOUBLE_EQ(intersect(q, ray({2.0, 1.0, 1}, {0, 0, -1})), 1.0);  // corner counts
    EXPECT_EQ(intersect(q, ray({-1, 0.5, 0}, {1, 0, 0})), kInf);          // grazing, in plane
    // A tilted ray from (0,0,1) through (1,0.5,0): distance √(1 + 0.25 + 1) = 1.5.
    EXPECT_NEAR(intersect(q, ray({0, 0, 1}, {1, 0.5, -1})), 1.5, 1e-12);
}

TEST(SimScene, AxisAlignedBoxOutsideInsideMissGrazing) {
    const Box b = make_box(Eigen::Vector3d(1, -1, -1), Eigen::Vector3d(3, 1, 1));
    EXPECT_DOUBLE_EQ(intersect(b, ray({0, 0, 0}, {1, 0, 0})), 1.0);
    EXPECT_DOUBLE_EQ(intersect(b, ray({2, 0, 0}, {1, 0, 0})), 1.0);   // inside: exit face x = 3
    EXPECT_DOUBLE_EQ(intersect(b, ray({2, 0, 0}, {0, 0, -1})), 1.0);  // inside: exit z = −1
    EXPECT_EQ(intersect(b, ray({0, 0, 0}, {-1, 0, 0})), kInf);        // pointing away
    EXPECT_EQ(intersect(b, ray({0, 1.5, 0}, {1, 0, 0})), kInf);       // passes beside
    // The box is closed: a ray running along its face y = 1 touches it at x = 1.
    EXPECT_DOUBLE_EQ(intersect(b, ray({0, 1, 0}, {1, 0, 0})), 1.0);
    // Diagonal entry through the corner edge region: from (0,-2,0) toward (2,0,0) enters y = -1
    // at x = 1, i.e. after √2.
    EXPECT_NEAR(intersect(b, ray({0, -2, 0}, {1, 1, 0})), std::sqrt(2.0), 1e-12);
}

TEST(SimScene, PosedBoxHitsItsRotatedCorner) {
    // Unit half-extent cube at (5,0,0) turned 45° about z: its corner points at −x, √2 from
    // the centre, so a ray along +x from the origin hits at 5 − √2.
    const Box b =
        make_box(Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(2, 2, 2), std::numbers::pi / 4);
    EXPECT_NEAR(intersect(b, ray({0, 0, 0}, {1, 0, 0})), 5.0 - std::sqrt(2.0), 1e-12);
    // Slightly above the top face (z = 1): miss.
    EXPECT_EQ(intersect(b, ray({0, 0, 1.001}, {1, 0, 0})), kInf);
}

TEST(SimScene, CylinderMantleCapsInsideTangent) {
    // Vertical, radius 1, z ∈ [−1, 1].
    const Cylinder c = make_cylinder({0, 0, -1}, {0, 0, 1}, 1.0);
    EXPECT_NEAR(intersect(c, ray({-5, 0, 0}, {1, 0, 0})), 4.0, 1e-12);
    EXPECT_NEAR(intersect(c, ray({0.5, 0, 5}, {0, 0, -1})), 4.0, 1e-12);  // top cap
    EXPECT_NEAR(intersect(c, ray({0.5, 0, -5}, {0, 0, 1})), 4.0, 1e-12);  // bottom cap
    EXPECT_NEAR(intersect(c, ray({0, 0, 0}, {1, 0, 0})), 1.0, 1e-12);     // inside: mantle
    EXPECT_NEAR(intersect(c, ray({0, 0, 0}, {0, 0, 1})), 1.0, 1e-12);     // inside: cap
    EXPECT_NEAR(intersect(c, ray({-5, 1, 0}, {1, 0, 0})), 5.0, 1e-12);    // tangent
    EXPECT_EQ(intersect(c, ray({-5, 1.001, 0}, {1, 0, 0})), kInf);
    EXPECT_EQ(intersect(c, ray({-5, 0, 1.001}, {1, 0, 0})), kInf);  // above the top
    EXPECT_EQ(intersect(c, ray({2, 0, 5}, {0, 0, -1})), kInf);      // parallel, outside
    // At 45° from (−2.9, 0, 3): the mantle point x = −1 would lie at z = 1.1, above the top,
    // so the ray lands on the cap at (−0.9, 0, 1), 2·√2 away.
    EXPECT_NEAR(intersect(c, ray({-2.9, 0, 3}, {1, 0, -1})), 2.0 * std::sqrt(2.0), 1e-12);
    // A horizontal cylinder along x (radius 0.5 around y = z = 0, x ∈ [0, 4]) seen from above.
    const Cylinder h = make_cylinder({0, 0, 0}, {4, 0, 0}, 0.5);
    EXPECT_NEAR(intersect(h, ray({2, 0, 3}, {0, 0, -1})), 2.5, 1e-12);
    EXPECT_NEAR(intersect(h, ray({-2, 0, 0}, {1, 0, 0})), 2.0, 1e-12);  // end cap
}

TEST(SimScene, SphereOutsideInsideTangentBehind) {
    const Sphere s{Eigen::Vector3d(0, 0, 0), 1.0};
    EXPECT_DOUBLE_EQ(intersect(s, ray({-5, 0, 0}, {1, 0, 0})), 4.0);
    EXPECT_DOUBLE_EQ(intersect(s, ray({0, 0, 0}, {0, 1, 0})), 1.0);   // inside
    EXPECT_DOUBLE_EQ(intersect(s, ray({-5, 1, 0}, {1, 0, 0})), 5.0);  // tangent (disc = 0)
    EXPECT_EQ(intersect(s, ray({-5, 1.0001, 0}, {1, 0, 0})), kInf);
    EXPECT_EQ(intersect(s, ray({5, 0, 0}, {1, 0, 0})), kInf);  // sphere behind
    // Off-centre chord: from (−5, 0.6, 0) the hit is at x = −0.8, 4.2 away.
    EXPECT_NEAR(intersect(s, ray({-5, 0.6, 0}, {1, 0, 0})), 4.2, 1e-12);
}

TEST(SimScene, BoundsContainSurfacePoints) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const std::vector<Primitive> prims = {
        make_quad({0, 0, 0}, {1, 2, 0}, {0, 0, 1.5}),
        make_box(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 0.5, 2), 0.7),
        make_cylinder({1, 1, 1}, {2, 3, 2.5}, 0.3),
        Sphere{Eigen::Vector3d(-1, 2, 0.5), 0.8},
    };
    for (const auto& p : prims) {
        const Eigen::AlignedBox3d box = bounds(p);
        const Eigen::Vector3d centre = box.center();
        for (int k = 0; k < 200; ++k) {
            // Shoot from far outside toward the box centre; the first hit must lie in the box.
            const Eigen::Vector3d from = centre + 20.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
            const Ray r = ray(from, centre - from + 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
            const double t = intersect(p, r);
            if (t == kInf) continue;
            const Eigen::Vector3d hit = r.origin + t * r.direction;
            EXPECT_TRUE(box.exteriorDistance(hit) < 1e-9) << hit.transpose();
        }
    }
}

TEST(SimScene, RayCasterEqualsBruteForce) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Scene scene;
    scene.add(Plane{Eigen::Vector3d::UnitZ(), -0.5});
    for (int i = 0; i < 400; ++i) {
        const Eigen::Vector3d c(20 * u(rng), 20 * u(rng), 3 * u(rng));
        switch (i % 4) {
            case 0:
                scene.add(make_box(
                    c,
                    Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.8 + Eigen::Vector3d::Constant(0.05),
                    6.0 * u(rng)));
                break;
            case 1:
                scene.add(Sphere{c, 0.05 + 0.4 * u(rng)});
                break;
            case 2:
                scene.add(make_cylinder(c, c + Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng)),
                                        0.05 + 0.2 * u(rng)));
                break;
            default:
                scene.add(make_quad(
                    c, Eigen::Vector3d(u(rng), 0.3 * u(rng), 0.0) + Eigen::Vector3d(0.1, 0, 0),
                    Eigen::Vector3d(0.0, 0.0, 0.2 + u(rng))));
        }
    }
    // Duplicate a primitive: equal distances must resolve to the lower index in both.
    scene.add(scene.primitives[1]);
    const RayCaster caster(scene);
    EXPECT_GT(caster.node_count(), 100u);
    int hits = 0;
    for (int k = 0; k < 20000; ++k) {
        const Eigen::Vector3d o(20 * u(rng), 20 * u(rng), 1.5 * u(rng));
        const Eigen::Vector3d d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.6);
        const Ray r = ray(o, d);
        const double t_max = k % 3 == 0 ? 2.0 : kInf;
        const RayHit fast = caster.cast(r, t_max);
        const RayHit slow = cast_brute_force(scene, r, t_max);
        ASSERT_EQ(fast.hit(), slow.hit()) << k;
        if (!fast.hit()) continue;
        ++hits;
        ASSERT_EQ(fast.t, slow.t) << k;
        ASSERT_EQ(fast.primitive, slow.primitive) << k;
        ASSERT_LT(fast.t, t_max);
    }
    EXPECT_GT(hits, 10000);
}

TEST(SimScene, EmptySceneAndPlanesOnly) {
    const Scene empty;
    const RayCaster none(empty);
    EXPECT_FALSE(none.cast(ray({0, 0, 0}, {1, 0, 0})).hit());
    Scene planes;
    planes.add(Plane{Eigen::Vector3d::UnitX(), 5.0});
    planes.add(Plane{Eigen::Vector3d::UnitX(), 3.0});
    const RayHit h = RayCaster(planes).cast(ray({0, 0, 0}, {1, 0, 0}));
    EXPECT_DOUBLE_EQ(h.t, 3.0);
    EXPECT_EQ(h.primitive, 1u);
}

TEST(SimScene, WallOpeningIsRecessed) {
    // Wall in the plane y = 0 along +x, 10 m long, 3 m high, facing −y; a door at x ∈ [2, 3],
    // z ∈ [0, 2] recessed 0.2 m (its leaf at y = +0.2).
    Scene scene;
    add_wall_with_openings(scene, {0, 0, 0}, Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(),
                           10.0, 3.0, {{2.0, 3.0, 0.0, 2.0}}, 0.2);
    const RayCaster caster(scene);
    EXPECT_NEAR(caster.cast(ray({2.5, -1, 1}, {0, 1, 0})).t, 1.2, 1e-12);    // door leaf
    EXPECT_NEAR(caster.cast(ray({5.0, -1, 1}, {0, 1, 0})).t, 1.0, 1e-12);    // wall
    EXPECT_NEAR(caster.cast(ray({2.5, -1, 2.5}, {0, 1, 0})).t, 1.0, 1e-12);  // above the door
    // Into the recess sideways, 0.1 m behind the face: the left reveal at x = 2.
    EXPECT_NEAR(caster.cast(ray({2.5, 0.1, 1}, {-1, 0, 0})).t, 0.5, 1e-12);
    // Watertight: no ray from in front of the wall toward it escapes.
    for (double x = 0.05; x < 10.0; x += 0.1) {
        for (double z = 0.05; z < 3.0; z += 0.1) {
            const RayHit h = caster.cast(ray({x, -1, z}, {0.3, 1, 0.1}));
            if (x + 0.3 * 1.2 < 9.95 && z + 0.1 * 1.2 < 2.95) {
                EXPECT_TRUE(h.hit()) << x << " " << z;
            }
        }
    }
}

TEST(SimScene, CorridorIsClosed) {
    // From inside the corridor every ray must hit something: floor, ceiling, walls, recesses
    // and end walls leave no gap (this catches seams between the wall pieces).
    CorridorSpec spec;
    spec.length_m = 30.0;
    const Scene scene = make_corridor(spec);
    const RayCaster caster(scene);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 20000; ++k) {
        const Eigen::Vector3d o(1.0 + 28.0 * u(rng), -1.0 + 2.0 * u(rng), 0.1 + 2.5 * u(rng));
        const Ray r = ray(o, {n(rng), n(rng), n(rng)});
        ASSERT_TRUE(caster.cast(r).hit()) << o.transpose() << " dir " << r.direction.transpose();
    }
}

TEST(SimScene, ObjectsHaveTheirParts) {
    Scene chair;
    add_chair(chair, {0, 0, 0}, 0.0);
    EXPECT_EQ(chair.primitives.size(), 8u);  // seat, four legs, two posts, back
    Scene person;
    add_person(person, {0, 0, 0}, 0.0);
    // A horizontal ray at chest height hits the torso (radius 0.17) head-on.
    EXPECT_NEAR(RayCaster(person).cast(ray({3, 0, 1.2}, {-1, 0, 0})).t, 3.0 - 0.17, 1e-9);
    // The head's top is at 1.67 + 0.11 = 1.78 m.
    const RayHit top = RayCaster(person).cast(ray({0.01, 0, 3}, {0, 0, -1}));
    EXPECT_NEAR(top.t, 3.0 - 1.78, 1e-9);
    Scene tree;
    add_tree(tree, {0, 0, 0}, 0.2, 3.0, 2.0);
    EXPECT_NEAR(RayCaster(tree).cast(ray({5, 0, 1}, {-1, 0, 0})).t, 4.8, 1e-9);
}

// A translated scene (one office, so every primitive kind a building uses, and a plane) seen
// along translated rays hits at the same distances as the original, by brute force.
TEST(SimScene, TranslatedSceneHitsAtTheSameDistances) {
    Scene scene;
    scene.add(Plane{Eigen::Vector3d(0.0, 0.6, 0.8), 0.3});
    scene.add(Sphere{{1.0, 2.0, 0.5}, 0.4});
    scene.add(make_cylinder({-1.0, 0.0, 0.0}, {-1.0, 0.0, 2.0}, 0.3));
    add_office(scene, 0.0, 0.0, 6.0, 5.0, 0.0, 2.7);
    const Eigen::Vector3d offset(3.5, -2.0, 7.0);
    const Scene moved = translated(scene, offset);
    ASSERT_EQ(moved.primitives.size(), scene.primitives.size());
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::size_t hits = 0;
    for (int k = 0; k < 300; ++k) {
        Ray ray;
        ray.origin = Eigen::Vector3d(3.0 + u(rng), 2.5 + u(rng), 1.2 + 0.5 * u(rng));
        ray.direction = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
        Ray ray_moved = ray;
        ray_moved.origin += offset;
        const RayHit a = cast_brute_force(scene, ray);
        const RayHit b = cast_brute_force(moved, ray_moved);
        ASSERT_EQ(a.hit(), b.hit());
        if (!a.hit()) continue;
        ++hits;
        EXPECT_NEAR(a.t, b.t, 1e-9);
        EXPECT_EQ(a.primitive, b.primitive);
    }
    EXPECT_EQ(hits, 300U);  // inside a closed office every ray hits something
}

}  // namespace
}  // namespace recur3d
