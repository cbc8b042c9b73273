//! `wbc-sim run --viewer` (feature `viewer`): MuJoCo's interactive viewer (mujoco-rs's native
//! viewer with its egui panel) on the running loop, paced to real time times a speed factor,
//! with the overlays of [`crate::video::overlay`] drawn into its scene.
//!
//! Mouse: MuJoCo's (drag to orbit, right-drag to pan, scroll to zoom, double-click selects a
//! body, Ctrl + Alt + drag pulls it: the force reaches the plant at the next frame). Keys:
//! Space pauses, `-` / `=` halve / double the speed (0.03–2× real time); F1 shows the viewer's
//! own keys. Closing the window ends the run there (the recording stops at that tick).

use std::cell::Cell;
use std::rc::Rc;
use std::time::{Duration, Instant};

use mujoco_rs::viewer::{egui, MjViewer};

use crate::observe::{Flow, Footprint, FrameInfo, Observer};
use crate::plant::Plant;
use crate::video::overlay::Overlay;

/// Simulated time between two viewer frames (s).
const PERIOD: f64 = 1.0 / 60.0;
/// Speed bounds (fractions of real time).
const SPEEDS: (f64, f64) = (1.0 / 32.0, 2.0);

/// What the egui panel and the loop share.
#[derive(Default)]
struct Controls {
    paused: Cell<bool>,
    speed: Cell<f64>,
    text: std::cell::RefCell<String>,
}

/// The [`Observer`] of `--viewer`.
pub struct LiveViewer {
    viewer: Option<MjViewer>,
    controls: Rc<Controls>,
    footprints: Vec<Footprint>,
    weight: f64,
    /// Wall clock and simulated time at the last change of pace.
    anchor: (Instant, f64, f64),
}

impl LiveViewer {
    /// A viewer starting at `speed` × real time; fails with a clear message without a display.
    pub fn new(speed: f64) -> Result<Self, String> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(format!(
                "--viewer-speed {speed}: a positive fraction of real time"
            ));
        }
        let display = ["DISPLAY", "WAYLAND_DISPLAY"]
            .iter()
            .any(|v| std::env::var_os(v).is_some_and(|x| !x.is_empty()));
        if !display {
            return Err(
                "--viewer needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set): \
                        on a headless machine render offscreen with --video, or start a virtual \
                        display (`xvfb-run -a wbc-sim run ... --viewer`)"
                    .into(),
            );
        }
        let controls = Controls::default();
        controls.speed.set(speed.clamp(SPEEDS.0, SPEEDS.1));
        Ok(Self {
            viewer: None,
            controls: Rc::new(controls),
            footprints: Vec::new(),
            weight: 1.0,
            anchor: (Instant::now(), 0.0, speed),
        })
    }

    /// Waits until the wall clock has caught up with simulated time `t` at the current speed,
    /// rendering meanwhile while paused.
    fn pace(&mut self, t: f64) -> Result<Flow, String> {
        let viewer = self.viewer.as_mut().ok_or("no viewer")?;
        loop {
            if !viewer.running() {
                return Ok(Flow::Stop);
            }
            let speed = self.controls.speed.get();
            if self.controls.paused.get() || speed != self.anchor.2 {
                // A pause or a new speed restarts the clock from here.
                self.anchor = (Instant::now(), t, speed);
            }
            if self.controls.paused.get() {
                viewer.render().map_err(|e| format!("viewer: {e}"))?;
                std::thread::sleep(Duration::from_millis(15));
                continue;
            }
            let due = (t - self.anchor.1) / speed;
            let elapsed = self.anchor.0.elapsed().as_secs_f64();
            if elapsed >= due {
                return Ok(Flow::Continue);
            }
            std::thread::sleep(Duration::from_secs_f64((due - elapsed).min(0.015)));
        }
    }
}

impl Observer for LiveViewer {
    fn period(&self) -> f64 {
        PERIOD
    }

    fn start(&mut self, plant: &mut Plant, footprints: &[Footprint]) -> Result<(), String> {
        let model = &plant.scene().model;
        self.weight = model.body_mass().iter().sum::<f64>() * model.opt().gravity[2].abs();
        self.footprints = footprints.to_vec();
        let mut viewer = MjViewer::builder()
            .window_name("wbc-sim")
            .max_user_geoms(500)
            .build_passive(model)
            .map_err(|e| format!("--viewer: cannot open MuJoCo's viewer: {e}"))?;
        let controls = self.controls.clone();
        viewer.add_ui_callback(move |ui, _| panel(ui, &controls));
        viewer.sync_data(plant.data_mut());
        viewer.render().map_err(|e| format!("viewer: {e}"))?;
        self.viewer = Some(viewer);
        self.anchor = (Instant::now(), 0.0, self.controls.speed.get());
        Ok(())
    }

    fn frame(&mut self, info: &FrameInfo, plant: &mut Plant) -> Result<Flow, String> {
        let overlay = Overlay::measure(info, plant, &self.footprints, self.weight, 4);
        *self.controls.text.borrow_mut() = overlay.text.clone();
        let viewer = self.viewer.as_mut().ok_or("no viewer")?;
        // The viewer's mouse perturbation lands in the plant's `xfrc_applied` here.
        viewer.sync_data(plant.data_mut());
        viewer
            .with_state_lock(|mut state| {
                let scene = state.user_scene_mut();
                scene.clear_geom();
                overlay.draw(scene);
            })
            .map_err(|_| "viewer: its state lock is poisoned".to_string())?;
        viewer.render().map_err(|e| format!("viewer: {e}"))?;
        self.pace(info.t)
    }

    fn finish(&mut self) -> Result<(), String> {
        // The run is over: keep the last frame on screen until the window is closed.
        if let Some(viewer) = self.viewer.as_mut() {
            self.controls
                .text
                .borrow_mut()
                .push_str("   (run finished)");
            while viewer.running() {
                viewer.render().map_err(|e| format!("viewer: {e}"))?;
                std::thread::sleep(Duration::from_millis(15));
            }
        }
        Ok(())
    }
}

/// The egui panel: the overlay's text line, pause and speed (also on Space, `-`, `=`).
fn panel(ui: &mut egui::Ui, c: &Controls) {
    let (space, slower, faster) = ui.input(|i| {
        (
            i.key_pressed(egui::Key::Space),
            i.key_pressed(egui::Key::Minus),
            i.key_pressed(egui::Key::Equals) || i.key_pressed(egui::Key::Plus),
        )
    });
    if space {
        c.paused.set(!c.paused.get());
    }
    let step = |k: f64| c.speed.set((c.speed.get() * k).clamp(SPEEDS.0, SPEEDS.1));
    if slower {
        step(0.5);
    }
    if faster {
        step(2.0);
    }
    egui::Window::new("wbc").show(ui.ctx(), |ui| {
        ui.label(c.text.borrow().as_str());
        let mut paused = c.paused.get();
        if ui.checkbox(&mut paused, "paused (Space)").changed() {
            c.paused.set(paused);
        }
        let mut speed = c.speed.get();
        let slider = egui::Slider::new(&mut speed, SPEEDS.0..=SPEEDS.1)
            .logarithmic(true)
            .text("× real time (- / =)");
        if ui.add(slider).changed() {
            c.speed.set(speed);
        }
    });
}
