//! `report.html`: one self-contained page per run, built from the files the run wrote beside its
//! samples (the video, `metrics.md` with its pass criteria, the SVG plots, and the scenario and
//! task files copied there), and [`comparison_page`]: several runs side by side
//! (`wbc-sim report DIR...`). Everything is inlined (the MP4 as a data URI, the SVGs as
//! markup), so a page can be mailed or attached to a CI run as one file.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The run's copy of its scenario file.
pub const SCENARIO_COPY: &str = "scenario.toml";
/// The run's copy of its task file.
pub const TASK_COPY: &str = "task.toml";
/// The page's file name.
pub const PAGE: &str = "report.html";
/// Videos larger than this are linked (relative path), not inlined (bytes).
const INLINE_VIDEO_MAX: u64 = 24 << 20;
/// Plots in display order (those present are shown).
const PLOTS: [&str; 10] = [
    "com.svg",
    "cop.svg",
    "forces.svg",
    "tilt.svg",
    "walk.svg",
    "gait.svg",
    "torques.svg",
    "temperatures.svg",
    "estimate.svg",
    "solve_time.svg",
];

/// What a run folder holds, as the page shows it.
#[derive(Clone, Debug)]
pub struct RunFiles {
    /// The folder.
    pub dir: PathBuf,
    /// Its name (the scenario's).
    pub name: String,
    /// The scenario's one-line description.
    pub description: String,
    /// `metrics.md`.
    pub metrics: String,
    /// The scenario and task file texts, if copied.
    pub scenario: Option<String>,
    /// The task file's text.
    pub task: Option<String>,
    /// `video.mp4`, if rendered.
    pub video: Option<PathBuf>,
    /// Plots present: file name and SVG text.
    pub plots: Vec<(String, String)>,
}

impl RunFiles {
    /// Reads a run folder (it must hold `metrics.md`).
    pub fn read(dir: &Path) -> Result<Self, String> {
        let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok();
        let metrics = read("metrics.md").ok_or_else(|| {
            format!(
                "{}: no metrics.md (not the output folder of a `wbc-sim run`)",
                dir.display()
            )
        })?;
        let scenario = read(SCENARIO_COPY);
        let description = scenario
            .as_deref()
            .and_then(|s| s.parse::<toml::Table>().ok())
            .and_then(|t| t.get("description")?.as_str().map(str::to_string))
            .unwrap_or_default();
        let video = Some(crate::video::video_path(dir)).filter(|p| p.is_file());
        let plots = PLOTS
            .iter()
            .filter_map(|n| read(n).map(|s| (n.to_string(), s)))
            .collect();
        Ok(Self {
            dir: dir.to_path_buf(),
            name: dir.file_name().map_or_else(
                || dir.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            ),
            description,
            metrics,
            scenario,
            task: read(TASK_COPY),
            video,
            plots,
        })
    }

    /// Whether every pass criterion of `metrics.md` passed (`None`: it has none).
    pub fn passed(&self) -> Option<bool> {
        let rows = criteria_rows(&self.metrics);
        (!rows.is_empty()).then(|| rows.iter().all(|r| r.last().is_some_and(|c| c == "yes")))
    }
}

/// Writes `dir/report.html` for the run in `dir`; returns its path.
pub fn write_run_page(dir: &Path) -> Result<PathBuf, String> {
    let run = RunFiles::read(dir)?;
    let out = dir.join(PAGE);
    std::fs::write(&out, run_page(&run)).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(out)
}

/// The page of one run.
pub fn run_page(run: &RunFiles) -> String {
    let mut h = head(&format!("wbc run: {}", run.name));
    let _ = write!(
        h,
        "<h1>{}</h1>\n<p class=\"desc\">{}</p>\n{}",
        esc(&run.name),
        esc(&run.description),
        verdict(run.passed())
    );
    h.push_str("<div class=\"top\">\n<div class=\"video\">");
    h.push_str(&video(run));
    h.push_str("</div>\n<div class=\"metrics\">");
    h.push_str(&markdown(&run.metrics));
    h.push_str("</div>\n</div>\n<h2>Plots</h2>\n<div class=\"plots\">\n");
    for (name, svg) in &run.plots {
        let _ = writeln!(
            h,
            "<figure>{}<figcaption>{}</figcaption></figure>",
            inline_svg(svg),
            esc(name)
        );
    }
    h.push_str("</div>\n");
    h.push_str(&sources(run));
    h.push_str(NOTE_VIDEO);
    h.push_str("</body>\n</html>\n");
    h
}

/// A page with `runs` side by side: their videos, one table of every metric (a column per
/// run), their pass criteria, their plots row by row, and their scenario and task files.
pub fn comparison_page(runs: &[RunFiles]) -> String {
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    let mut h = head(&format!("wbc runs: {}", names.join(" vs ")));
    let _ = writeln!(h, "<h1>{}</h1>", esc(&names.join(" · ")));
    let cols = format!("repeat({}, minmax(0, 1fr))", runs.len());
    let _ = writeln!(
        h,
        "<div class=\"side\" style=\"grid-template-columns: {cols}\">"
    );
    for r in runs {
        let _ = writeln!(
            h,
            "<div><h2>{}</h2><p class=\"desc\">{}</p>{}{}</div>",
            esc(&r.name),
            esc(&r.description),
            verdict(r.passed()),
            video(r)
        );
    }
    h.push_str("</div>\n<h2>Metrics</h2>\n");
    h.push_str(&merged_metrics(runs));
    h.push_str("<h2>Pass criteria</h2>\n");
    let _ = writeln!(
        h,
        "<div class=\"side\" style=\"grid-template-columns: {cols}\">"
    );
    for r in runs {
        let rows = criteria_rows(&r.metrics);
        let _ = write!(h, "<div><h3>{}</h3>", esc(&r.name));
        if rows.is_empty() {
            h.push_str("<p>no pass criteria</p>");
        } else {
            h.push_str(&html_table(
                &["criterion", "value", "bound", "pass"].map(String::from),
                &rows,
            ));
        }
        h.push_str("</div>\n");
    }
    h.push_str("</div>\n<h2>Plots</h2>\n");
    let mut plot_names: Vec<&str> = Vec::new();
    for r in runs {
        for (n, _) in &r.plots {
            if !plot_names.contains(&n.as_str()) {
                plot_names.push(n);
            }
        }
    }
    for name in plot_names {
        let _ = writeln!(
            h,
            "<h3>{}</h3>\n<div class=\"side\" style=\"grid-template-columns: {cols}\">",
            esc(name)
        );
        for r in runs {
            match r.plots.iter().find(|(n, _)| n == name) {
                Some((_, svg)) => {
                    let _ = writeln!(h, "<figure>{}</figure>", inline_svg(svg));
                }
                None => h.push_str("<figure><p>–</p></figure>\n"),
            }
        }
        h.push_str("</div>\n");
    }
    let _ = writeln!(
        h,
        "<h2>Sources</h2>\n<div class=\"side\" style=\"grid-template-columns: {cols}\">"
    );
    for r in runs {
        let _ = writeln!(h, "<div><h3>{}</h3>{}</div>", esc(&r.name), sources(r));
    }
    h.push_str("</div>\n");
    h.push_str(NOTE_VIDEO);
    h.push_str("</body>\n</html>\n");
    h
}

/// Notes on each video element, once the browser has decoded its first frame, its size and
/// duration (`data-video="960x540 12.50 s"`): what the CI test reads from the DOM.
const NOTE_VIDEO: &str = "<script>document.querySelectorAll('video').forEach(function(v){\
function note(){v.dataset.video=v.videoWidth+'x'+v.videoHeight+' '+v.duration.toFixed(2)+' s';}\
if(v.readyState>=2){note();}else{v.addEventListener('loadeddata',note);}});</script>\n";

/// Writes the comparison page of the runs in `dirs` to `out`.
pub fn write_comparison(dirs: &[PathBuf], out: &Path) -> Result<(), String> {
    let runs = dirs
        .iter()
        .map(|d| RunFiles::read(d))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    std::fs::write(out, comparison_page(&runs)).map_err(|e| format!("{}: {e}", out.display()))
}

fn head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        esc(title)
    )
}

const STYLE: &str = "body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}\
h1{font-size:1.6em;margin:0 0 .2em}h2{margin-top:1.4em;border-bottom:1px solid #ddd}\
.desc{color:#555;margin:.2em 0 .6em}\
.verdict{display:inline-block;padding:.15em .6em;border-radius:4px;font-weight:600}\
.pass{background:#d9f2dd;color:#15632a}.fail{background:#fadbd8;color:#922}\
.top{display:flex;flex-wrap:wrap;gap:1.5em;align-items:flex-start}\
.video{flex:1 1 560px;max-width:960px}video{width:100%;background:#000}\
.metrics{flex:1 1 420px}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.2em .5em;\
text-align:left;vertical-align:top}th{background:#f3f3f3}\
td.no{background:#fadbd8;font-weight:600}td.yes{background:#eef8ef}\
.plots{display:grid;grid-template-columns:repeat(auto-fill,minmax(480px,1fr));gap:1em}\
.side{display:grid;gap:1em}figure{margin:0}figure svg{width:100%;height:auto}\
figcaption{color:#666;font-size:.9em}pre{background:#f7f7f7;padding:.6em;overflow:auto;\
font-size:12px}details{margin:.4em 0}summary{cursor:pointer;font-weight:600}";

fn verdict(passed: Option<bool>) -> String {
    match passed {
        Some(true) => "<p><span class=\"verdict pass\">all pass criteria met</span></p>\n".into(),
        Some(false) => {
            "<p><span class=\"verdict fail\">a pass criterion failed</span></p>\n".into()
        }
        None => String::new(),
    }
}

/// The video element (inlined as a data URI up to [`INLINE_VIDEO_MAX`]), or a note.
fn video(run: &RunFiles) -> String {
    let Some(path) = &run.video else {
        return "<p class=\"novideo\">no video (run with <code>--video</code>)</p>".into();
    };
    let size = std::fs::metadata(path).map_or(u64::MAX, |m| m.len());
    let src = if size <= INLINE_VIDEO_MAX {
        match std::fs::read(path) {
            Ok(bytes) => format!("data:video/mp4;base64,{}", base64(&bytes)),
            Err(_) => return "<p class=\"novideo\">video unreadable</p>".into(),
        }
    } else {
        // Too large to inline: beside the page.
        path.file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    };
    format!(
        "<video id=\"video-{}\" controls autoplay muted loop playsinline preload=\"auto\" \
         src=\"{src}\"></video>",
        esc(&run.name)
    )
}

fn sources(run: &RunFiles) -> String {
    let mut h = String::new();
    for (label, text) in [("scenario", &run.scenario), ("task file", &run.task)] {
        if let Some(t) = text {
            let _ = writeln!(
                h,
                "<details><summary>{label}</summary><pre>{}</pre></details>",
                esc(t)
            );
        }
    }
    h
}

/// SVG markup without its XML declaration.
fn inline_svg(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |i| &svg[i..])
}

/// The pipe tables of `md` as HTML tables, its other lines as paragraphs.
fn markdown(md: &str) -> String {
    let mut h = String::new();
    let mut table: Vec<Vec<String>> = Vec::new();
    let flush = |table: &mut Vec<Vec<String>>, h: &mut String| {
        if let Some((head, rows)) = table.split_first() {
            h.push_str(&html_table(head, rows));
        }
        table.clear();
    };
    for line in md.lines() {
        let l = line.trim();
        if l.starts_with('|') {
            let cells = cells(l);
            // The `|---|---|` separator row.
            if !cells
                .iter()
                .all(|c| c.chars().all(|ch| ch == '-' || ch == ':'))
            {
                table.push(cells);
            }
            continue;
        }
        flush(&mut table, &mut h);
        if let Some(title) = l.strip_prefix('#') {
            let _ = writeln!(h, "<h3>{}</h3>", esc(title.trim_start_matches('#').trim()));
        } else if !l.is_empty() {
            let _ = writeln!(h, "<p>{}</p>", esc(l));
        }
    }
    flush(&mut table, &mut h);
    h
}

fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner.split('|').map(|c| c.trim().to_string()).collect()
}

fn html_table(head: &[String], rows: &[Vec<String>]) -> String {
    let mut h = String::from("<table>\n<tr>");
    for c in head {
        let _ = write!(h, "<th>{}</th>", esc(c));
    }
    h.push_str("</tr>\n");
    for r in rows {
        h.push_str("<tr>");
        for c in r {
            let plain = c.trim_matches('*');
            let class = match plain {
                "yes" => " class=\"yes\"",
                "NO" => " class=\"no\"",
                _ => "",
            };
            let _ = write!(h, "<td{class}>{}</td>", esc(plain));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    h
}

/// The rows of the `| criterion | value | bound | pass |` table.
fn criteria_rows(md: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut inside = false;
    for line in md.lines().map(str::trim) {
        if !line.starts_with('|') {
            inside = false;
            continue;
        }
        let c = cells(line);
        if c.first().is_some_and(|h| h == "criterion") {
            inside = true;
        } else if inside && !c.iter().all(|x| x.chars().all(|ch| ch == '-' || ch == ':')) {
            rows.push(
                c.into_iter()
                    .map(|x| x.trim_matches('*').to_string())
                    .collect(),
            );
        }
    }
    rows
}

/// The `| metric | value |` tables of every run merged: a row per metric, a column per run.
fn merged_metrics(runs: &[RunFiles]) -> String {
    let mut keys: Vec<String> = Vec::new();
    let per_run: Vec<Vec<(String, String)>> = runs
        .iter()
        .map(|r| {
            let mut inside = false;
            let mut kv = Vec::new();
            for line in r.metrics.lines().map(str::trim) {
                if !line.starts_with('|') {
                    inside = false;
                    continue;
                }
                let c = cells(line);
                if c.first().is_some_and(|h| h == "metric") {
                    inside = true;
                } else if inside && c.len() >= 2 && !c[0].chars().all(|ch| ch == '-') {
                    kv.push((c[0].clone(), c[1].clone()));
                }
            }
            kv
        })
        .collect();
    for kv in &per_run {
        for (k, _) in kv {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    let mut head = vec!["metric".to_string()];
    head.extend(runs.iter().map(|r| r.name.clone()));
    let rows: Vec<Vec<String>> = keys
        .iter()
        .map(|k| {
            let mut row = vec![k.clone()];
            row.extend(per_run.iter().map(|kv| {
                kv.iter()
                    .find(|(key, _)| key == k)
                    .map_or("–".to_string(), |(_, v)| v.clone())
            }));
            row
        })
        .collect();
    html_table(&head, &rows)
}

/// HTML text escaping.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

/// Standard base64 (RFC 4648, padded), for the inlined video.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i)) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
    }

    #[test]
    fn markdown_tables_become_html_with_verdict_cells() {
        let md = "| metric | value |\n|---|---|\n| fell | no |\n\n\
                  | criterion | value | bound | pass |\n|---|---|---|---|\n| slip | 1 mm | ≤ 2 mm | yes |\n\
                  | tilt | 3° | ≤ 1° | **NO** |\n";
        let h = markdown(md);
        assert_eq!(h.matches("<table>").count(), 2);
        assert!(h.contains("<td class=\"no\">NO</td>"));
        assert_eq!(criteria_rows(md).len(), 2);
        let run = RunFiles {
            dir: PathBuf::new(),
            name: "r".into(),
            description: String::new(),
            metrics: md.into(),
            scenario: None,
            task: None,
            video: None,
            plots: Vec::new(),
        };
        assert_eq!(run.passed(), Some(false));
        let merged = merged_metrics(&[run.clone(), run]);
        assert!(merged.contains("<th>r</th><th>r</th>"));
    }
}
