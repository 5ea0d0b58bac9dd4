//! The built-in test scene: a stone floor, boxes and pillars, and a row of spheres from rough
//! to smooth and from dielectric to metal, under a low moon. Needs no files.

use glam::{Mat4, Quat, Vec3};

use super::{meshgen, CameraStart, Draw, Effect, Material, Scene, Sun};

pub fn demo() -> Scene {
    let meshes = vec![meshgen::plane(), meshgen::cube(), meshgen::sphere(48, 24)];
    let (plane, cube, sphere) = (0, 1, 2);
    let mut draws = Vec::new();
    let stone = Material::dielectric(Vec3::new(0.20, 0.19, 0.18), 0.85);
    draws.push(Draw {
        anim: None,
        morph_weights: Vec::new(),
        mesh: plane,
        transform: Mat4::from_scale(Vec3::new(40.0, 1.0, 40.0)),
        material: stone,
    });

    // Pillars along both sides.
    for i in 0..5 {
        for side in [-1.0f32, 1.0] {
            let t = Mat4::from_scale_rotation_translation(
                Vec3::new(0.8, 4.0, 0.8),
                Quat::IDENTITY,
                Vec3::new(side * 6.0, 2.0, -4.0 * i as f32 + 2.0),
            );
            draws.push(Draw {
                anim: None,
                morph_weights: Vec::new(),
                mesh: cube,
                transform: t,
                material: Material::dielectric(Vec3::new(0.30, 0.28, 0.26), 0.9),
            });
        }
    }
    // A few crates, rotated.
    let wood = Material::dielectric(Vec3::new(0.40, 0.24, 0.12), 0.7);
    for (i, (x, z, s, a)) in
        [(-2.5f32, -1.0f32, 1.0f32, 0.3f32), (-3.2, -2.4, 0.7, 1.1), (3.0, -6.0, 1.4, -0.5)].iter().enumerate()
    {
        let t = Mat4::from_scale_rotation_translation(
            Vec3::splat(*s),
            Quat::from_rotation_y(*a),
            Vec3::new(*x, s * 0.5, *z),
        );
        let material = if i == 2 { Material::metal(Vec3::new(0.56, 0.57, 0.58), 0.45) } else { wood };
        draws.push(Draw { anim: None, morph_weights: Vec::new(), mesh: cube, transform: t, material });
    }
    // Spheres: roughness left to right, metal in the back row.
    for i in 0..5 {
        let rough = 0.1 + 0.2 * i as f32;
        let x = -3.0 + 1.5 * i as f32;
        let gold = Vec3::new(1.0, 0.78, 0.34);
        let red = Vec3::new(0.6, 0.05, 0.04);
        draws.push(Draw {
            anim: None,
            morph_weights: Vec::new(),
            mesh: sphere,
            transform: Mat4::from_scale_rotation_translation(Vec3::splat(1.1), Quat::IDENTITY, Vec3::new(x, 0.55, 1.5)),
            material: Material::dielectric(red, rough),
        });
        draws.push(Draw {
            anim: None,
            morph_weights: Vec::new(),
            mesh: sphere,
            transform: Mat4::from_scale_rotation_translation(
                Vec3::splat(1.1),
                Quat::IDENTITY,
                Vec3::new(x, 0.55, -3.5),
            ),
            material: Material::metal(gold, rough),
        });
    }

    let sun = Sun { direction: Vec3::new(-0.7, 0.45, 0.3).normalize(), color: Vec3::new(0.85, 0.9, 1.0), ambient: 1.0 };
    let camera =
        CameraStart { position: Vec3::new(0.0, 2.6, 8.5), target: Vec3::new(0.0, 0.8, -1.5), fov_y_degrees: 60.0 };
    Scene { meshes, draws, ..Scene::empty("demo".into(), sun, camera, [Effect::Sky].into_iter().collect()) }
}
