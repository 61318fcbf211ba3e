//! What the binary's end-to-end tests share: running it, scratch folders, reading its files.

#![allow(dead_code)] // each test crate uses its own share of these

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `cassie-rl` binary.
pub fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cassie-rl"))
}

/// A fresh folder under the temporary directory, unique to this test process.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cassie-rl-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `cmd` to the end: whether it succeeded, and its stdout and stderr.
pub fn run(cmd: &mut Command) -> (bool, String) {
    let out = cmd.output().expect("the binary runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

/// Whether `path` holds a whole SVG document.
pub fn is_svg(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .is_ok_and(|s| s.contains("<svg") && s.trim_end().ends_with("</svg>"))
}

/// Whether `path` holds a PNG that decodes, at least `min_width` px wide, with drawing on it
/// (not one colour all over).
pub fn is_png(path: &Path, min_width: u32) -> bool {
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let Ok(mut reader) = png::Decoder::new(std::io::BufReader::new(file)).read_info() else {
        return false;
    };
    let mut pixels = vec![0; reader.output_buffer_size()];
    let Ok(info) = reader.next_frame(&mut pixels) else {
        return false;
    };
    let pixels = &pixels[..info.buffer_size()];
    let first = &pixels[..4.min(pixels.len())];
    info.width >= min_width && pixels.chunks(first.len().max(1)).any(|p| p != first)
}

/// The CSV's rows without its timing columns: what two runs with the same seeds agree on.
pub fn rows_without_times(path: &Path) -> Vec<String> {
    rows_with_columns(path, |name| !name.contains("Time"))
}

/// The CSV's rows, each with only the columns whose header `keep` accepts.
pub fn rows_with_columns(path: &Path, keep: impl Fn(&str) -> bool) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let kept: Vec<usize> = (0..header.len()).filter(|&i| keep(header[i])).collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            kept.iter().map(|&i| f[i]).collect::<Vec<_>>().join(",")
        })
        .collect()
}

/// Waits (at most two minutes) until the CSV at `path` has `rows` rows below its header.
pub fn wait_for_rows(path: &Path, rows: usize) {
    let started = std::time::Instant::now();
    while std::fs::read_to_string(path).map_or(0, |t| t.lines().count()) < rows + 1 {
        assert!(
            started.elapsed().as_secs() < 120,
            "{} has fewer than {rows} rows after 2 minutes",
            path.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Sends `signal` (`INT`, `TERM`, `KILL`) to the process `pid`.
#[cfg(unix)]
pub fn signal(pid: u32, signal: &str) {
    let sent = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success(), "kill -{signal} {pid}");
}
