//! The frame's uniforms from the camera, the sun, the settings and the frame's features, and
//! the sun's shadow projection fitted to the view.

use super::features::Features;
use super::frame_data::{Camera, FrameUniforms, View};
use super::passes::environment::PREFILTERED_LEVELS;
use super::shadow_fit;
use super::shared_constants as sc;
use crate::scene::Sun;
use crate::settings::{Settings, Tonemap};

/// Everything the uniforms are made of besides the camera.
pub struct UniformInputs<'a> {
    pub settings: &'a Settings,
    pub features: &'a Features,
    pub view: View,
    pub sun: Sun,
    pub scene_bounds: (glam::Vec3, glam::Vec3),
    /// Width, height of the output.
    pub size: [u32; 2],
    /// Width, height the scene is rendered at (`render_scale`): the scene passes' viewport.
    pub render_size: [u32; 2],
    pub light_count: u32,
    /// Levels of the sky cube.
    pub sky_levels: u32,
    /// Seconds since the renderer started.
    pub time: f32,
}

/// The uniforms, with the camera's and the sun's view-projections (culling uses them).
pub fn frame_uniforms(camera: &Camera, i: &UniformInputs<'_>) -> (FrameUniforms, glam::Mat4, glam::Mat4) {
    let s = i.settings;
    // The output's aspect: a rounded render size must not stretch the picture.
    let aspect = i.size[0] as f32 / i.size[1] as f32;
    let vp = camera.projection(aspect) * camera.view();
    let shadow = &s.shadow;
    let towards_sun = i.sun.direction.normalize_or(glam::Vec3::Y);
    let fit = shadow_fit::fit(camera, aspect, towards_sun, shadow.distance, shadow.size, i.scene_bounds);
    let bloom = &s.bloom;
    // What the lighting pipelines are specialised on, in the same words.
    let key = &i.features.shading;
    let u = FrameUniforms {
        view_proj: vp.to_cols_array(),
        inv_view_proj: vp.inverse().to_cols_array(),
        camera_pos: camera.position.extend(1.0).to_array(),
        sun_dir: towards_sun.extend(s.sun_intensity).to_array(),
        sun_color: i.sun.color.extend(i.sun.ambient).to_array(),
        viewport: [i.render_size[0], i.render_size[1], i.view.shader_value(), i.features.frame_flags()],
        params: [
            s.exposure,
            i.time,
            camera.near,
            match s.tonemap {
                Tonemap::Aces => sc::TONEMAP_ACES,
                Tonemap::Neutral => sc::TONEMAP_NEUTRAL,
            } as f32,
        ],
        view: camera.view().to_cols_array(),
        lights: [i.light_count, key.culling, key.stored_position as u32, key.shading_off as u32],
        shadow_view_proj: fit.view_proj.to_cols_array(),
        shadow_params: [
            shadow.min_variance,
            shadow.bleed_reduction,
            // About one and a half texels along the normal, and a texel's depth: the unit of
            // the depth tests' slope-scaled bias (lighting.comp).
            1.5 * fit.texel_m,
            fit.texel_m / fit.depth_range_m.max(1e-6),
        ],
        // z: the moments' precision, which the VSM bound allows for (shadow.glsl).
        shadow_mode: [key.shadow_filter, shadow.size, shadow.moment_bits, 0],
        post: [bloom.intensity, bloom.threshold, bloom.knee, bloom.levels as f32],
        env: [key.ibl, i.sky_levels, PREFILTERED_LEVELS, key.diffuse],
    };
    (u, vp, fit.view_proj)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_default_tile_is_the_shaders() {
        assert_eq!(crate::settings::Settings::default().tile, super::sc::TILE_SIZE);
    }
}
