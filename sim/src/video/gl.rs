//! An offscreen OpenGL context for MuJoCo's renderer, without a window or a display.
//!
//! EGL's device platform (`EGL_EXT_device_enumeration`) lists the GPUs and, with Mesa, a
//! software device (llvmpipe): a 1×1 pbuffer on the first device that gives an OpenGL
//! compatibility context is enough, because MuJoCo renders into its own offscreen framebuffer
//! (`mjr_setBuffer(mjFB_OFFSCREEN)`), sized by the model's `<visual><global offwidth offheight>`.
//! libEGL is loaded at run time (glutin's `egl` backend), so a build links no GL library and a
//! machine without EGL gets an error here, not at start-up.

use std::num::NonZeroU32;

use glutin::api::egl::context::PossiblyCurrentContext;
use glutin::api::egl::device::Device;
use glutin::api::egl::display::Display;
use glutin::api::egl::surface::Surface;
use glutin::config::{ConfigSurfaceTypes, ConfigTemplateBuilder};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, Version};
use glutin::prelude::*;
use glutin::surface::{PbufferSurface, SurfaceAttributesBuilder};

/// What a person needs to read when no context can be made.
pub const EGL_HINT: &str = "offscreen rendering needs EGL with an OpenGL driver: on Debian/Ubuntu \
     `apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri` (scripts/setup.sh does it as root); \
     Mesa renders in software where there is no GPU";

/// A current OpenGL context on a pbuffer, kept alive (and current on the creating thread) for
/// the lifetime of the value.
pub struct Offscreen {
    // Field order: the context goes before the surface it is current on.
    context: PossiblyCurrentContext,
    surface: Surface<PbufferSurface>,
    /// Which EGL device it runs on (for reports).
    pub device: String,
}

impl Offscreen {
    /// Opens a context on the first EGL device that gives one.
    pub fn new() -> Result<Self, String> {
        let devices =
            Device::query_devices().map_err(|e| format!("no EGL devices ({e}); {EGL_HINT}"))?;
        let mut errors = Vec::new();
        for device in devices {
            match Self::on(&device) {
                Ok(o) => return Ok(o),
                Err(e) => errors.push(format!("{}: {e}", describe(&device))),
            }
        }
        if errors.is_empty() {
            errors.push("EGL lists no device".into());
        }
        Err(format!(
            "no OpenGL context on any EGL device ({}); {EGL_HINT}",
            errors.join("; ")
        ))
    }

    fn on(device: &Device) -> Result<Self, glutin::error::Error> {
        // SAFETY: `device` comes from `query_devices` and outlives the call.
        let display = unsafe { Display::with_device(device, None)? };
        let template = ConfigTemplateBuilder::new()
            .with_surface_type(ConfigSurfaceTypes::PBUFFER)
            .with_depth_size(24)
            .with_stencil_size(8)
            .build();
        // SAFETY: the template holds only standard attributes.
        let config = unsafe { display.find_configs(template)? }
            .next()
            .ok_or(glutin::error::ErrorKind::NotSupported("no pbuffer config"))?;
        // MuJoCo's renderer uses the fixed-function pipeline: a compatibility profile.
        let attributes = ContextAttributesBuilder::new()
            .with_profile(GlProfile::Compatibility)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(2, 0))))
            .build(None);
        // SAFETY: display and config belong together; no window handle is involved.
        let context = unsafe { display.create_context(&config, &attributes)? };
        let one = NonZeroU32::MIN;
        let surface_attributes = SurfaceAttributesBuilder::<PbufferSurface>::new().build(one, one);
        // SAFETY: as above; the pbuffer is 1×1 (MuJoCo draws into its own framebuffer).
        let surface = unsafe { display.create_pbuffer_surface(&config, &surface_attributes)? };
        let context = context.make_current(&surface)?;
        Ok(Self {
            context,
            surface,
            device: describe(device),
        })
    }

    /// Makes the context current on this thread again (after another context was).
    pub fn make_current(&self) -> Result<(), String> {
        self.context
            .make_current(&self.surface)
            .map_err(|e| format!("EGL make current: {e}"))
    }
}

/// A device as a report names it.
fn describe(device: &Device) -> String {
    if device.extensions().contains("EGL_MESA_device_software") {
        "EGL software device (Mesa llvmpipe)".to_string()
    } else if let Some(path) = device.drm_device_node_path() {
        format!("EGL device {}", path.display())
    } else {
        format!("EGL device {}", device.name().unwrap_or("(unnamed)"))
    }
}
