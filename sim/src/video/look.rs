//! What the rendered scene looks like beyond the robot, added to the MuJoCo spec only when a run
//! is filmed or viewed (`SimOptions::visual`): a checkered floor (so that walking shows against
//! the ground under a tracking camera), a sky gradient and a directional light. Materials,
//! textures and lights change no dynamics.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::MjtBuiltin;

use crate::load::FLOOR;

/// Floor squares of 0.25 m (a 2×2 checker texture repeated twice per metre).
const FLOOR_REPEAT: [f32; 2] = [2.0, 2.0];

/// Dresses `spec`'s floor, sky and light for rendering.
pub fn dress(spec: &mut MjSpec) {
    spec.add_texture()
        .with_name("wbc_floor")
        .with_type(MjtTexture::mjTEXTURE_2D)
        .with_builtin(MjtBuiltin::mjBUILTIN_CHECKER)
        .with_rgb1([0.36, 0.40, 0.45])
        .with_rgb2([0.26, 0.29, 0.33])
        .with_width(256)
        .with_height(256);
    let floor = spec.add_material().with_name("wbc_floor");
    floor.set_texture(MjtTextureRoleBase::mjTEXROLE_RGB, "wbc_floor");
    *floor.texrepeat_mut() = FLOOR_REPEAT;
    floor.set_texuniform(true);
    spec.add_texture()
        .with_name("wbc_sky")
        .with_type(MjtTexture::mjTEXTURE_SKYBOX)
        .with_builtin(MjtBuiltin::mjBUILTIN_GRADIENT)
        .with_rgb1([0.62, 0.72, 0.84])
        .with_rgb2([0.95, 0.96, 0.98])
        .with_width(64)
        .with_height(64);
    for g in spec.geom_iter_mut() {
        if g.name() == FLOOR {
            g.set_material("wbc_floor");
        }
    }
    let light = spec.world_body_mut().add_light();
    light.set_type(MjtLightType::mjLIGHT_DIRECTIONAL);
    *light.dir_mut() = [0.3, 0.2, -1.0];
    *light.diffuse_mut() = [0.55, 0.55, 0.55];
    *light.specular_mut() = [0.1, 0.1, 0.1];
    light.set_castshadow(false);
}
