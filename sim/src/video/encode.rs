//! Frames → files through ffmpeg: raw RGB frames piped into an H.264 MP4 while the run goes, then
//! the README's small loops (animated WebP and GIF) made from that MP4.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// What a person reads when ffmpeg is not there.
pub const FFMPEG_HINT: &str = "`--video` encodes with ffmpeg (libx264, libwebp): on Debian/Ubuntu \
     `apt-get install ffmpeg` (scripts/setup.sh does it as root), or set WBC_FFMPEG to its path";

/// The ffmpeg program: `WBC_FFMPEG`, else `ffmpeg` on the PATH.
pub fn ffmpeg() -> PathBuf {
    std::env::var_os("WBC_FFMPEG").map_or_else(|| PathBuf::from("ffmpeg"), PathBuf::from)
}

/// Checks that ffmpeg runs and has the encoders `--video` uses.
pub fn check_ffmpeg() -> Result<(), String> {
    let out = Command::new(ffmpeg())
        .args(["-hide_banner", "-encoders"])
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run `{}`: {e}; {FFMPEG_HINT}", ffmpeg().display()))?;
    let list = String::from_utf8_lossy(&out.stdout);
    let missing: Vec<&str> = ["libx264", "libwebp_anim"]
        .into_iter()
        .filter(|e| !list.contains(e))
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "`{}` has no {} encoder; {FFMPEG_HINT}",
            ffmpeg().display(),
            missing.join(" or ")
        ))
    }
}

/// An H.264 MP4 being written from raw frames.
pub struct Mp4 {
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    path: PathBuf,
    frame_bytes: usize,
}

impl Mp4 {
    /// Starts ffmpeg writing `path` from `width`×`height` RGB frames at `fps`, given bottom row
    /// first (as OpenGL reads them: ffmpeg flips them).
    pub fn start(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, String> {
        let size = format!("{width}x{height}");
        let rate = format!("{fps}");
        let mut child = Command::new(ffmpeg())
            .args(["-hide_banner", "-loglevel", "error", "-y"])
            .args([
                "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", &size, "-r", &rate,
            ])
            .args([
                "-i", "-", "-vf", "vflip", "-c:v", "libx264", "-preset", "veryfast",
            ])
            .args([
                "-crf",
                "23",
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
            ])
            .arg(path)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot run `{}`: {e}; {FFMPEG_HINT}", ffmpeg().display()))?;
        let stdin = child.stdin.take();
        Ok(Self {
            child: Some(child),
            stdin,
            path: path.to_path_buf(),
            frame_bytes: 3 * width as usize * height as usize,
        })
    }

    /// Appends a frame (`3 · width · height` bytes).
    pub fn write(&mut self, rgb: &[u8]) -> Result<(), String> {
        debug_assert_eq!(rgb.len(), self.frame_bytes);
        let stdin = self.stdin.as_mut().ok_or("the ffmpeg pipe is closed")?;
        if stdin.write_all(rgb).is_err() {
            // ffmpeg stopped: its own message says why.
            self.stdin = None;
            return Err(self.wait().err().unwrap_or_else(|| "ffmpeg stopped".into()));
        }
        Ok(())
    }

    /// Closes the stream and waits for the file.
    pub fn finish(mut self) -> Result<PathBuf, String> {
        self.stdin = None;
        self.wait()?;
        Ok(self.path)
    }

    fn wait(&mut self) -> Result<(), String> {
        self.stdin = None;
        let Some(child) = self.child.take() else {
            return Err("ffmpeg already stopped".into());
        };
        let out = child
            .wait_with_output()
            .map_err(|e| format!("ffmpeg: {e}"))?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!(
                "ffmpeg failed writing {}: {}",
                self.path.display(),
                String::from_utf8_lossy(&out.stderr).trim()
            ))
        }
    }
}

/// A README loop made from an MP4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loop {
    /// Animated WebP (lossy; smaller).
    Webp,
    /// Animated GIF (a 128-colour palette computed from the clip).
    Gif,
}

impl Loop {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Loop::Webp => "webp",
            Loop::Gif => "gif",
        }
    }
}

/// Writes `out` from the MP4 `mp4`, `width` pixels wide (height to scale) at `fps`.
pub fn make_loop(mp4: &Path, out: &Path, kind: Loop, width: u32, fps: f64) -> Result<(), String> {
    let scale = format!("fps={fps},scale={width}:-2:flags=lanczos");
    let mut cmd = Command::new(ffmpeg());
    cmd.args(["-hide_banner", "-loglevel", "error", "-y", "-i"])
        .arg(mp4);
    match kind {
        Loop::Webp => {
            cmd.args(["-vf", &scale, "-c:v", "libwebp_anim", "-lossless", "0"])
                .args(["-quality", "60", "-compression_level", "6", "-loop", "0"]);
        }
        Loop::Gif => {
            let graph = format!(
                "{scale},split[a][b];[a]palettegen=max_colors=128:stats_mode=diff[p];\
                 [b][p]paletteuse=dither=bayer:bayer_scale=4:diff_mode=rectangle"
            );
            cmd.args(["-vf", &graph, "-loop", "0"]);
        }
    }
    let out_status = cmd
        .arg(out)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run `{}`: {e}; {FFMPEG_HINT}", ffmpeg().display()))?;
    if out_status.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ffmpeg failed writing {}: {}",
            out.display(),
            String::from_utf8_lossy(&out_status.stderr).trim()
        ))
    }
}
