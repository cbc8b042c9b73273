//! `wbc-compile --watch`: a check when started, another on each save, each one's diagnostics
//! (file:line:col, code, hint) or `ok` on stdout, and a clean exit (code 0) on SIGINT.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

/// Lines of the watcher's stdout until one contains `want` (at most 60 s: a check compiles the
/// spec and runs a dry tick).
fn until(lines: &Receiver<String>, want: &str) -> Vec<String> {
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut seen = Vec::new();
    while let Some(left) = deadline.checked_duration_since(Instant::now()) {
        match lines.recv_timeout(left) {
            Ok(l) => {
                let done = l.contains(want);
                seen.push(l);
                if done {
                    return seen;
                }
            }
            Err(_) => break,
        }
    }
    panic!(
        "no line with `{want}` within 60 s; saw:\n{}",
        seen.join("\n")
    );
}

/// Saves `text` as an editor does: a new file renamed over the old one (no half-written file
/// for the watcher to read).
fn save(path: &Path, text: &str) {
    let tmp = path.with_extension("toml.tmp");
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

#[test]
fn watch_rechecks_on_save_and_stops_on_sigint() {
    let dir = std::env::temp_dir().join(format!("wbc-watch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("balance.toml");
    // The TALOS example with its URDF path made absolute, so that it compiles from here.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let good = std::fs::read_to_string(root.join("examples/talos_balance.toml"))
        .unwrap()
        .replace("urdf = \"../", &format!("urdf = \"{}/", root.display()));
    std::fs::write(&spec, &good).unwrap();

    let mut child = Command::new(env!("CARGO_BIN_EXE_wbc-compile"))
        .args(["--watch", "--poll-ms", "50"])
        .arg(&spec)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = channel();
    let out = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(out).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });

    let first = until(&rx, ": ok");
    assert!(first.iter().all(|l| !l.contains("error[")), "{first:?}");

    // A save with a typo in the friction coefficient's key and a negative gain.
    let bad = good
        .replacen("mu = ", "muu = ", 1)
        .replacen("kp = 10.0", "kp = -10.0", 1);
    assert_ne!(bad, good);
    save(&spec, &bad);
    let second = until(&rx, "error");
    let second = [second, until(&rx, "errors,")].concat().join("\n");
    assert!(second.contains("balance.toml:"), "{second}");
    assert!(second.contains("error[E002]"), "{second}");
    assert!(second.contains("did you mean `mu`?"), "{second}");
    assert!(second.contains("error[E007]"), "{second}");

    // Fixed again: ok again.
    save(&spec, &good);
    until(&rx, ": ok");

    // SAFETY: signalling our own child process.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let deadline = Instant::now() + Duration::from_secs(10);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the watcher did not stop within 10 s of SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(0));
    let _ = std::fs::remove_dir_all(&dir);
}
