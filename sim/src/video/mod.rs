//! `wbc-sim run --video`: the run rendered offscreen by MuJoCo's own renderer (`mjr_render`)
//! with the robot's visual meshes, a camera tracking the robot, the overlays of [`overlay`], and
//! encoded by ffmpeg into an H.264 MP4 (plus a WebP and a GIF loop for READMEs).
//!
//! The OpenGL context is an EGL pbuffer ([`gl`]): no window and no display; where there is no
//! GPU, Mesa's llvmpipe renders in software. The frames are taken by an [`Observer`] between
//! ticks, so the controller's timed step never includes them, and a run without `--video` takes
//! no frame and loads no visual mesh.

pub mod encode;
pub mod gl;
pub mod look;
pub mod overlay;

use std::path::{Path, PathBuf};
use std::time::Instant;

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_rendering::{MjrContext, MjrRectangle, MjtFont, MjtGridPos};
use mujoco_rs::wrappers::mj_visualization::MjvScene;

use crate::observe::{Flow, Footprint, FrameInfo, Observer};
use crate::plant::Plant;
use crate::scene::HIDDEN_GROUP;
use encode::{Loop, Mp4};
use overlay::Overlay;

/// How a run is filmed.
#[derive(Clone, Debug)]
pub struct VideoOptions {
    /// Frame size (pixels).
    pub width: u32,
    /// Frame height (pixels).
    pub height: u32,
    /// Frames per second of simulated time (the video plays in real time).
    pub fps: f64,
    /// Camera: follows the robot's CoM ([`CameraMode::Track`]) or stays where it starts.
    pub camera: CameraMode,
    /// Camera azimuth (deg, MuJoCo's convention: 90 looks along +y) and elevation (deg).
    pub azimuth: f64,
    /// Camera elevation (deg, negative: from above).
    pub elevation: f64,
    /// Camera distance in robot CoM heights.
    pub distance: f64,
    /// Draw the overlays ([`overlay`]) and the text line.
    pub overlays: bool,
    /// The MP4 to write; `None`: frames only (kept with `keep_frames`, for tests).
    pub mp4: Option<PathBuf>,
    /// README loops to make from the MP4: kind, width (pixels), frame rate.
    pub loops: Vec<(Loop, u32, f64)>,
    /// Keep every frame in memory (top row first), for tests.
    pub keep_frames: bool,
    /// Opacity of the robot's visual meshes (1: opaque), so that the CoM and the contact force
    /// arrows inside its legs show through.
    pub robot_alpha: f32,
}

impl Default for VideoOptions {
    fn default() -> Self {
        Self {
            width: 960,
            height: 540,
            fps: 30.0,
            camera: CameraMode::Track,
            azimuth: 150.0,
            elevation: -15.0,
            distance: 3.5,
            overlays: true,
            mp4: None,
            loops: Vec::new(),
            keep_frames: false,
            robot_alpha: 0.7,
        }
    }
}

/// Where the camera looks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraMode {
    /// MuJoCo's tracking camera on the robot's root body (it looks at the robot's CoM).
    Track,
    /// A fixed camera aimed at the robot's initial CoM.
    Fixed,
}

/// What a filmed run produced.
#[derive(Clone, Debug, Default)]
pub struct VideoReport {
    /// Frames rendered.
    pub frames: usize,
    /// Wall time spent rendering and reading back frames (s).
    pub render: f64,
    /// Of which: building MuJoCo's scene and the overlays (s).
    pub update: f64,
    /// Of which: reading the pixels back (s); the rest is `mjr_render` and the text.
    pub readback: f64,
    /// Wall time spent handing frames to ffmpeg (s): it encodes in parallel, in its own process.
    pub encode: f64,
    /// Files written (MP4 first, then the loops).
    pub files: Vec<PathBuf>,
    /// The EGL device that rendered.
    pub device: String,
}

impl VideoReport {
    /// Rendering cost per frame (ms).
    pub fn ms_per_frame(&self) -> f64 {
        1e3 * self.render / self.frames.max(1) as f64
    }
}

/// MuJoCo's renderer on an offscreen context.
struct Renderer {
    // Drop order: MuJoCo's context and scene before the GL context they live in.
    context: MjrContext,
    scene: MjvScene,
    gl: gl::Offscreen,
    camera: MjvCamera,
    option: MjvOption,
    viewport: MjrRectangle,
    rgb: Vec<u8>,
    alpha: f32,
    /// Per model geom: a visual mesh (group 1).
    visual: Vec<bool>,
}

impl Renderer {
    fn new(model: &MjModel, o: &VideoOptions, root: usize, com: [f64; 3]) -> Result<Self, String> {
        let gl = gl::Offscreen::new()?;
        // SAFETY: `gl` made its context current on this thread; it outlives `context` (field
        // order) and stays on this thread (neither type is Send).
        let mut context = unsafe { MjrContext::new(model) };
        context.resize_offscreen(o.width, o.height);
        context.offscreen();
        context.change_font(MjtFontScale::mjFONTSCALE_150);
        // Room for the model's geoms, MuJoCo's own decorations and ours.
        let scene = MjvScene::new(model, model.ffi().ngeom as usize + 2000);
        let mut camera = match o.camera {
            CameraMode::Track => MjvCamera::new_tracking(root),
            CameraMode::Fixed => {
                let mut c = MjvCamera::new_free(model);
                c.lookat = com;
                c
            }
        };
        camera.distance = o.distance * com[2].max(0.3);
        camera.azimuth = o.azimuth;
        camera.elevation = o.elevation;
        let mut option = MjvOption::default();
        // The robot's collision geoms are hidden when its visual meshes are there.
        option.geomgroup[HIDDEN_GROUP as usize] = 0;
        Ok(Self {
            context,
            scene,
            gl,
            camera,
            option,
            viewport: MjrRectangle::new(0, 0, o.width as i32, o.height as i32),
            rgb: vec![0; 3 * o.width as usize * o.height as usize],
            alpha: o.robot_alpha.clamp(0.0, 1.0),
            visual: model
                .geom_group()
                .iter()
                .map(|&g| g == crate::scene::VISUAL_GROUP)
                .collect(),
        })
    }

    /// Renders `data` with `overlay` into `self.rgb` (bottom row first); returns the seconds
    /// spent building the scene and reading back.
    fn render(
        &mut self,
        data: &mut MjData<&MjModel>,
        overlay: Option<&Overlay>,
    ) -> Result<(f64, f64), String> {
        self.gl.make_current()?;
        let start = Instant::now();
        self.scene
            .update(data, &self.option, &MjvPerturb::default(), &mut self.camera);
        if self.alpha < 1.0 {
            // SAFETY: only the colour of geoms MuJoCo just wrote is changed.
            for g in unsafe { self.scene.geoms_mut() } {
                let id = g.objid as usize;
                if g.objtype == MjtObj::mjOBJ_GEOM as i32 && self.visual.get(id) == Some(&true) {
                    g.rgba[3] *= self.alpha;
                }
            }
        }
        if let Some(o) = overlay {
            o.draw(&mut self.scene);
        }
        let update = start.elapsed().as_secs_f64();
        self.scene.render(&self.viewport, &self.context);
        if let Some(o) = overlay {
            let max = (self.viewport.width.max(0) as u32 / overlay::CHAR_WIDTH_PX) as usize;
            self.context.overlay(
                MjtFont::mjFONT_NORMAL,
                MjtGridPos::mjGRID_TOPLEFT,
                self.viewport,
                &overlay::wrap(&o.text, max),
                None,
            );
        }
        let read = Instant::now();
        self.context
            .read_pixels(Some(&mut self.rgb), None, &self.viewport)
            .map_err(|e| format!("reading the frame: {e}"))?;
        Ok((update, read.elapsed().as_secs_f64()))
    }
}

/// The [`Observer`] of `--video`.
pub struct VideoRecorder {
    options: VideoOptions,
    renderer: Option<Renderer>,
    mp4: Option<Mp4>,
    footprints: Vec<Footprint>,
    weight: f64,
    report: VideoReport,
    frames: Vec<Vec<u8>>,
}

impl VideoRecorder {
    /// A recorder with these options; checks ffmpeg first when an MP4 is asked for.
    pub fn new(options: VideoOptions) -> Result<Self, String> {
        if options.width < 16 || options.height < 16 || options.width % 2 + options.height % 2 > 0 {
            return Err(format!(
                "video size {}x{}: even numbers of at least 16 pixels (H.264 halves them)",
                options.width, options.height
            ));
        }
        if !(options.fps.is_finite() && options.fps > 0.0) {
            return Err(format!("video frame rate {}: positive", options.fps));
        }
        if options.mp4.is_some() {
            encode::check_ffmpeg()?;
        }
        Ok(Self {
            options,
            renderer: None,
            mp4: None,
            footprints: Vec::new(),
            weight: 1.0,
            report: VideoReport::default(),
            frames: Vec::new(),
        })
    }

    /// What was rendered and written so far.
    pub fn report(&self) -> &VideoReport {
        &self.report
    }

    /// The frames kept (`keep_frames`), top row first, `3 · width · height` bytes each.
    pub fn frames(&self) -> &[Vec<u8>] {
        &self.frames
    }

    fn take(&mut self, plant: &mut Plant, overlay: Option<&Overlay>) -> Result<(), String> {
        let renderer = self.renderer.as_mut().ok_or("no renderer")?;
        let start = Instant::now();
        let (update, readback) = renderer.render(plant.data_mut(), overlay)?;
        self.report.render += start.elapsed().as_secs_f64();
        self.report.update += update;
        self.report.readback += readback;
        self.report.frames += 1;
        if self.options.keep_frames {
            let row = 3 * self.options.width as usize;
            let flipped: Vec<u8> = renderer
                .rgb
                .chunks_exact(row)
                .rev()
                .flatten()
                .copied()
                .collect();
            self.frames.push(flipped);
        }
        if let Some(mp4) = &mut self.mp4 {
            let start = Instant::now();
            mp4.write(&renderer.rgb)?;
            self.report.encode += start.elapsed().as_secs_f64();
        }
        Ok(())
    }
}

impl Observer for VideoRecorder {
    fn period(&self) -> f64 {
        1.0 / self.options.fps
    }

    fn start(&mut self, plant: &mut Plant, footprints: &[Footprint]) -> Result<(), String> {
        let scene = plant.scene();
        let model = &scene.model;
        let data = plant.data_mut();
        let com = data.subtree_com()[scene.root_body];
        let mass: f64 = model.body_mass().iter().sum();
        self.weight = mass * model.opt().gravity[2].abs();
        self.footprints = footprints.to_vec();
        let renderer = Renderer::new(model, &self.options, scene.root_body, com)
            .map_err(|e| format!("--video: {e}"))?;
        self.report.device = renderer.gl.device.clone();
        self.renderer = Some(renderer);
        if let Some(path) = &self.options.mp4 {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            }
            let o = &self.options;
            self.mp4 = Some(Mp4::start(path, o.width, o.height, o.fps)?);
        }
        Ok(())
    }

    fn frame(&mut self, info: &FrameInfo, plant: &mut Plant) -> Result<Flow, String> {
        let overlay = self
            .options
            .overlays
            .then(|| Overlay::measure(info, plant, &self.footprints, self.weight, 4));
        self.take(plant, overlay.as_ref())?;
        Ok(Flow::Continue)
    }

    fn finish(&mut self) -> Result<(), String> {
        // The GL context is released before the encoders run.
        self.renderer = None;
        if let Some(mp4) = self.mp4.take() {
            let path = mp4.finish()?;
            for &(kind, width, fps) in &self.options.loops {
                let out = path.with_extension(kind.extension());
                encode::make_loop(&path, &out, kind, width, fps)?;
                self.report.files.push(out);
            }
            self.report.files.insert(0, path);
        }
        Ok(())
    }
}

/// The file names of a run's video in `dir`.
pub fn video_path(dir: &Path) -> PathBuf {
    dir.join("video.mp4")
}
