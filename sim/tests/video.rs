//! `--video` and `report.html` in CI (issue #17): one second of a closed-loop squat rendered
//! offscreen at low resolution (EGL, software rendering through Mesa), its frames checked — none
//! blank, not all identical, the robot moving in them — and the run's page opened in headless
//! Chromium, its DOM and screenshot checked for the video and the tables.
//!
//! Needs EGL + Mesa, ffmpeg and Chromium (scripts/setup.sh installs them as root).

use std::path::{Path, PathBuf};
use std::process::Command;

use wbc_sim::metrics;
use wbc_sim::page;
use wbc_sim::report;
use wbc_sim::run::run_observed;
use wbc_sim::scenario::Scenario;
use wbc_sim::video::{CameraMode, VideoOptions, VideoRecorder};

const W: u32 = 192;
const H: u32 = 144;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// TALOS squatting 15 cm within the first second (talos_squat's reference, 4× faster).
fn quick_squat() -> Scenario {
    let mut s = Scenario::load(root().join("scenarios/talos_squat.toml")).expect("scenario");
    s.duration = 1.0;
    for r in &mut s.reference {
        for w in &mut r.waypoints {
            w.t /= 4.0;
            for x in &mut w.offset {
                *x *= 0.5;
            }
        }
    }
    s.sim.visual = true;
    s
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wbc-video-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Mean and standard deviation of a frame's bytes.
fn stats(frame: &[u8]) -> (f64, f64) {
    let n = frame.len() as f64;
    let mean = frame.iter().map(|&b| b as f64).sum::<f64>() / n;
    let var = frame
        .iter()
        .map(|&b| (b as f64 - mean).powi(2))
        .sum::<f64>()
        / n;
    (mean, var.sqrt())
}

/// Pixels whose colour differs by more than 24 (sum over channels) between two frames.
fn changed(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(3)
        .zip(b.chunks_exact(3))
        .filter(|(p, q)| {
            p.iter()
                .zip(q.iter())
                .map(|(x, y)| x.abs_diff(*y) as u32)
                .sum::<u32>()
                > 24
        })
        .count()
}

#[test]
fn one_second_renders_a_moving_robot_and_its_page_opens_in_chromium() {
    let scenario = quick_squat();
    let program = scenario.build_program().expect("program");
    let dir = out_dir("squat");

    // Fixed camera, no overlays: only the robot can change between frames.
    let options = VideoOptions {
        width: W,
        height: H,
        fps: 12.0,
        camera: CameraMode::Fixed,
        overlays: false,
        mp4: None,
        keep_frames: true,
        ..VideoOptions::default()
    };
    let mut plain = VideoRecorder::new(options.clone()).expect("recorder");
    run_observed(&scenario, &program, &scenario.push, Some(&mut plain)).expect("run");
    let frames = plain.frames();
    assert!(
        (12..=14).contains(&frames.len()),
        "{} frames for 1 s at 12 fps",
        frames.len()
    );
    for (i, f) in frames.iter().enumerate() {
        assert_eq!(f.len(), (3 * W * H) as usize);
        let (mean, sd) = stats(f);
        assert!(
            sd > 12.0 && mean > 8.0 && mean < 247.0,
            "frame {i} is blank (mean {mean:.1}, sd {sd:.1})"
        );
    }
    let pairs = frames.windows(2).filter(|w| w[0] != w[1]).count();
    assert!(pairs > frames.len() / 2, "frames mostly identical");
    let moved = changed(&frames[0], frames.last().unwrap());
    let share = moved as f64 / (W * H) as f64;
    assert!(
        share > 0.01,
        "the robot does not move: {moved} pixels ({:.2} %) changed from the first frame to the \
         last with a fixed camera",
        100.0 * share
    );
    eprintln!(
        "{} frames {W}x{H}: {:.1} ms/frame on {}; {:.1} % of the pixels changed over the squat",
        frames.len(),
        plain.report().ms_per_frame(),
        plain.report().device,
        100.0 * share
    );

    // The same second tracked, with overlays, into an MP4 and a WebP; then the run's page.
    let mp4 = dir.join("video.mp4");
    let mut filmed = VideoRecorder::new(VideoOptions {
        camera: CameraMode::Track,
        overlays: true,
        mp4: Some(mp4.clone()),
        loops: vec![(wbc_sim::video::encode::Loop::Webp, W, 12.0)],
        ..options
    })
    .expect("recorder (ffmpeg installed by scripts/setup.sh)");
    let rec = run_observed(&scenario, &program, &scenario.push, Some(&mut filmed)).expect("run");
    assert!(
        filmed.frames()[0] != frames[0],
        "overlays and tracking change the picture"
    );
    let bytes = std::fs::read(&mp4).expect("video.mp4");
    assert!(bytes.len() > 1000 && &bytes[4..8] == b"ftyp", "an MP4 file");
    assert!(dir.join("video.webp").is_file());

    let m = metrics::compute(&rec);
    let mut text = metrics::table(&rec, &m);
    text.push_str("\n| criterion | value | bound | pass |\n|---|---|---|---|\n");
    for c in metrics::check(&m, &scenario.criteria) {
        let pass = if c.pass { "yes" } else { "**NO**" };
        text.push_str(&format!(
            "| {} | {} | {} | {pass} |\n",
            c.name, c.value, c.bound
        ));
    }
    report::write_all(&rec, &m, &text, &dir).expect("plots");
    std::fs::copy(
        root().join("scenarios/talos_squat.toml"),
        dir.join(page::SCENARIO_COPY),
    )
    .unwrap();
    std::fs::copy(scenario.spec_path(), dir.join(page::TASK_COPY)).unwrap();
    let html = page::write_run_page(&dir).expect("page");
    check_in_chromium(&html);
}

/// Opens `html` in headless Chromium: the DOM after load must hold the decoded video (the page
/// notes its size and duration once Chromium has decoded it) and the tables; the screenshot must
/// show the video (dark pixels) on the page (white).
fn check_in_chromium(html: &Path) {
    let chromium = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| Command::new(c).arg("--version").output().is_ok())
        .expect("Chromium (apt-get install chromium; scripts/setup.sh does it as root)");
    let url = format!("file://{}", html.canonicalize().unwrap().display());
    let flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--hide-scrollbars",
        "--autoplay-policy=no-user-gesture-required",
        "--virtual-time-budget=8000",
        "--window-size=1280,1000",
    ];
    let dom = Command::new(chromium)
        .args(flags)
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .expect("chromium --dump-dom");
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(dom.contains("<video"), "no video element in the DOM");
    assert!(
        dom.contains("data-video=\"192x144"),
        "Chromium did not decode the video (no data-video note on the page)"
    );
    let tables = dom.matches("<table").count();
    assert!(
        tables >= 2,
        "{tables} tables (metrics and pass criteria expected)"
    );
    assert!(dom.contains("criterion") && dom.contains("CoM error RMS"));
    assert!(dom.contains("<svg"), "no plot");

    let shot = html.with_file_name("screenshot.png");
    let status = Command::new(chromium)
        .args(flags)
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .output()
        .expect("chromium --screenshot");
    assert!(shot.is_file(), "no screenshot: {status:?}");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let px = |x: u32, y: u32| {
        let i = (y * info.width + x) as usize * channels;
        (buf[i] as u32 + buf[i + 1] as u32 + buf[i + 2] as u32) / 3
    };
    let (mut white, mut dark, mut n) = (0, 0, 0);
    for y in (0..info.height).step_by(4) {
        for x in (0..info.width).step_by(4) {
            let v = px(x, y);
            n += 1;
            white += (v > 245) as usize;
            dark += (v < 200) as usize;
        }
    }
    assert!(
        white > n / 5,
        "the page background is missing ({white} of {n} white)"
    );
    assert!(
        dark > n / 50,
        "the screenshot shows no video or tables ({dark} of {n} pixels not light)"
    );
    eprintln!(
        "page {}: {tables} tables, screenshot {}x{} ({} % of it not light)",
        html.display(),
        info.width,
        info.height,
        100 * dark / n
    );
}
